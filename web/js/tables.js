// The study view's tables: every number of the summary (one row per algorithm and
// MPR, per-car columns carN_*) and the resolved parameters as dotted keys.

import { ci } from './summary.js';

// summary/2's measures (docs/summary.md): iteration measures, then crash ones.
const SSM_KEYS = ['tet_s', 'tit_s2', 'drac_max_mps2', 'mttc_min_s'];
const SSM_CRASH_KEYS = ['delta_v_front_mps', 'delta_v_rear_mps', 'injury_risk'];
const MEASURE_PARTS = [['mean', (m) => m?.mean], ['ci95_lo', (m) => ci(m?.ci95, 0)], ['ci95_hi', (m) => ci(m?.ci95, 1)],
  ['median', (m) => m?.median], ['p95', (m) => m?.p95]];

function hasSsmPoints(summary) {
  return ((summary && summary.points) || []).some((p) => p.ssm);
}

export function carNumbers(summary) {
  const cars = new Set();
  for (const p of (summary && summary.points) || []) for (const c of p.by_car || []) cars.add(c.car);
  return [...cars].sort((a, b) => a - b);
}

// One row per (algorithm, MPR) point with every scalar of the summary.
export function summaryColumns(summary) {
  const cols = [
    ['algorithm', (p) => p.algorithm],
    ['mpr', (p) => p.mpr],
    ['iterations', (p) => p.iterations],
    ['crashes', (p) => p.crashes ?? null],
    ['crash_rate', (p) => p.crash_rate],
    ['crash_rate_ci95_lo', (p) => ci(p.crash_rate_ci95, 0)],
    ['crash_rate_ci95_hi', (p) => ci(p.crash_rate_ci95, 1)],
    ['any_crash_probability', (p) => p.any_crash_probability],
    ['mean_crashes_per_iteration', (p) => p.mean_crashes_per_iteration],
    ['energy_loss_per_crash_kj_mean', (p) => p.energy_loss_per_crash_kj?.mean ?? null],
    ['energy_loss_per_crash_kj_median', (p) => p.energy_loss_per_crash_kj?.median ?? null],
    ['energy_loss_per_crash_kj_p95', (p) => p.energy_loss_per_crash_kj?.p95 ?? null],
    ['mean_energy_loss_per_iteration_kj', (p) => p.mean_energy_loss_per_iteration_kj],
    ['min_gap_m_mean', (p) => p.min_gap_m?.mean ?? null],
    ['min_gap_m_p5', (p) => p.min_gap_m?.p5 ?? null],
    ['min_ttc_s_median', (p) => p.min_ttc_s?.median ?? null],
    ['min_ttc_s_p5', (p) => p.min_ttc_s?.p5 ?? null],
  ];
  const ssm = hasSsmPoints(summary);
  if (ssm) {
    cols.push(['ssm_status', (p) => p.ssm?.status ?? null]);
    for (const k of [...SSM_KEYS, ...SSM_CRASH_KEYS]) {
      for (const [part, get] of MEASURE_PARTS) cols.push([`${k}_${part}`, (p) => get(p.ssm?.[k]) ?? null]);
    }
    cols.push(['drac_conflict_probability', (p) => p.ssm?.drac_conflict_probability ?? null]);
    cols.push(['mttc_none', (p) => p.ssm?.mttc_none ?? null]);
  }
  for (const car of carNumbers(summary)) {
    const get = (p) => (p.by_car || []).find((c) => c.car === car);
    cols.push([`car${car}_crashes`, (p) => get(p)?.crashes ?? null]);
    cols.push([`car${car}_probability`, (p) => get(p)?.probability ?? null]);
    cols.push([`car${car}_ci95_lo`, (p) => ci(get(p)?.ci95, 0)]);
    cols.push([`car${car}_ci95_hi`, (p) => ci(get(p)?.ci95, 1)]);
  }
  if (ssm) {
    for (const car of carNumbers(summary)) {
      const get = (p) => (p.ssm?.by_car || []).find((c) => c.car === car);
      for (const k of SSM_CRASH_KEYS) cols.push([`car${car}_${k}_mean`, (p) => get(p)?.[k]?.mean ?? null]);
    }
  }
  return cols;
}

export function summaryTable(summary) {
  const cols = summaryColumns(summary);
  const points = [...((summary && summary.points) || [])];
  return {
    header: cols.map(([name]) => name),
    rows: points.map((p) => cols.map(([, get]) => {
      const v = get(p);
      return v === undefined ? null : v;
    })),
  };
}

// Nested config -> [[dotted key, value]], sorted by key.
export function flattenConfig(obj, prefix = '', out = []) {
  if (obj === null || typeof obj !== 'object' || Array.isArray(obj)) {
    out.push([prefix, obj]);
    return out;
  }
  const keys = Object.keys(obj).sort();
  if (!keys.length && prefix) out.push([prefix, {}]);
  for (const k of keys) flattenConfig(obj[k], prefix ? `${prefix}.${k}` : k, out);
  return prefix ? out : out.sort((a, b) => (a[0] < b[0] ? -1 : a[0] > b[0] ? 1 : 0));
}

export function configValueText(v) {
  if (v === null || v === undefined) return '—';
  if (typeof v === 'object') return JSON.stringify(v);
  return String(v);
}
