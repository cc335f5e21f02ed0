// Summary documents shaped like platoonlab.summary/1, built here so each test can
// see (and vary) the numbers it asserts on.

export function point(algorithm, mpr, { iterations = 100, byCar = null, hist = null } = {}) {
  const cars = byCar || [2, 3, 4, 5, 6, 7, 8, 9, 10, 11].map((car) => ({ car, crashes: 12 - car }));
  const crashes = cars.reduce((s, c) => s + c.crashes, 0);
  const counts = hist || [crashes - 2, 2, 0, 0];
  return {
    algorithm, mpr, iterations, crashes,
    crash_rate: crashes / (iterations * 10),
    crash_rate_ci95: [crashes / (iterations * 10) - 0.01, crashes / (iterations * 10) + 0.01],
    any_crash_probability: Math.min(1, crashes / iterations),
    mean_crashes_per_iteration: crashes / iterations,
    energy_loss_per_crash_kj: crashes ? { mean: 20, median: 15, p95: 60 } : { mean: null, median: null, p95: null },
    mean_energy_loss_per_iteration_kj: (20 * crashes) / iterations,
    by_car: cars.map((c) => ({ ...c, probability: c.crashes / iterations, ci95: [0, (c.crashes + 3) / iterations] })),
    energy_histogram: { edges_kj: [0, 20, 40, 60, 80], counts },
    min_gap_m: { mean: 1.5, p5: 0.05 },
    min_ttc_s: { median: 0.5, p5: 0.02 },
  };
}

export function summary(algorithms = ['SD', 'DB'], mprs = [0, 0.5, 1], extra = {}) {
  const points = [];
  for (const a of algorithms) for (const m of mprs) points.push(point(a, m));
  return { schema: 'platoonlab.summary/1', seed: 7, config: { 'sd.time_headway_s': 1, 'crash.restitution': 0 }, points, ...extra };
}

export function trajectory(nCars = 11, steps = 20, crashes = [{ car: 3, time_s: 0.5, impact_speed_mps: 2.5 }]) {
  const cars = [];
  for (let c = 1; c <= nCars; c++) cars.push({ car: c, type: c === 1 ? 'leader' : c % 2 ? 'HV' : 'ICV' });
  const samples = [];
  for (let k = 0; k < steps; k++) {
    const t = k * 0.1; // binary floats on purpose: 0.30000000000000004
    for (const c of cars) samples.push({ t, car: c.car, type: c.type, x: -40 * (c.car - 1) + 28 * t, v: 28 - k, a: -5, a_des: -5, gap: c.car === 1 ? null : 30, crash: false });
  }
  return { algorithm: 'SD', mpr: 0.5, iteration: 3, dt_s: 0.1, cars, samples, crashes };
}

// A point's "ssm" object of platoonlab.summary/2 (docs/summary.md): every measure
// with mean `scale * k` for its k-th key, CIs +-10 %, by car for the crash measures.
export function ssmOf(scale = 1, { status = 'recorded', iterations = 100, crashes = 20, cars = [2, 3, 4] } = {}) {
  const measure = (mean, n) => (status === 'not_recorded' || n === 0
    ? { n: 0, mean: null, ci95: null, p5: null, median: null, p95: null }
    : { n, mean, ci95: [mean * 0.9, mean * 1.1], p5: mean / 2, median: mean, p95: mean * 2 });
  const recorded = status === 'not_recorded' ? 0 : iterations;
  const keys = ['tet_s', 'tit_s2', 'drac_max_mps2', 'mttc_min_s'];
  const crashKeys = ['delta_v_front_mps', 'delta_v_rear_mps', 'injury_risk'];
  const out = { status, recorded_iterations: recorded, unrecorded_iterations: iterations - recorded };
  keys.forEach((k, i) => { out[k] = measure(scale * (i + 1), recorded); });
  out.drac_conflict_probability = recorded ? 0.25 : null;
  out.drac_conflict_ci95 = recorded ? [0.2, 0.3] : null;
  out.mttc_none = 0;
  out.recorded_crashes = recorded ? crashes : 0;
  out.unrecorded_crashes = recorded ? 0 : crashes;
  crashKeys.forEach((k, i) => { out[k] = measure(scale * (i + 5), recorded ? crashes : 0); });
  out.by_car = cars.map((car) => {
    const c = { car };
    crashKeys.forEach((k, i) => { c[k] = measure(scale * (i + 5) * car, recorded ? 5 : 0); });
    return c;
  });
  if (status === 'not_recorded') out.note = 'records stored before the surrogate safety measures existed (migration 0007) have them empty (null); they are left out here';
  return out;
}

// summary/2: summary() with an "ssm" per point.
export function summary2(algorithms = ['SD', 'DB'], mprs = [0, 0.5, 1], opts = {}) {
  const s = summary(algorithms, mprs);
  s.schema = 'platoonlab.summary/2';
  s.ssm_params = { ttc_threshold_s: 3, drac_threshold_mps2: 3, injury_dv50_mps: 31.7398, injury_shape: 4 };
  s.points.forEach((p, i) => { p.ssm = ssmOf(1 + i / 10, opts); });
  return s;
}
