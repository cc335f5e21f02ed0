// Reading a sweep study's summary (docs/api.md, "Sweeps and comparisons"): the
// swept keys and their values, a point's name as /compare and /differences take
// it ("SD@0.5@hv.reaction_time_s.mean=1.2"), and the measures the sweep views
// draw — each with its value and 95 % CI from a summary point and, where the
// server pairs it, the metric name of /compare and /differences.

import { sameMpr } from './format.js';
import { ci } from './summary.js';
import { SSM_MEASURES } from './specs/ssm.js';

// The swept keys in the order the server lists them in a point's "sweep".
export function sweepKeysOf(summary) {
  for (const p of (summary && summary.points) || []) if (p.sweep && typeof p.sweep === 'object') return Object.keys(p.sweep);
  return [];
}

// The values of one swept key, ascending, without repeats.
export function sweepValuesOf(summary, key) {
  const out = [];
  for (const p of (summary && summary.points) || []) {
    const v = p.sweep ? p.sweep[key] : undefined;
    if (typeof v === 'number' && !out.some((x) => sameMpr(x, v))) out.push(v);
  }
  return out.sort((a, b) => a - b);
}

// Numbers in a point name: the shortest text that reads back as the same double.
function num(v) { return String(Number(v)); }

// "SD@0.5@k1=v1@k2=v2": what /compare's a and b and /differences' baseline take.
export function pointName(algorithm, mpr, sweep = {}) {
  let s = `${algorithm}@${num(mpr)}`;
  for (const [k, v] of Object.entries(sweep || {})) s += `@${k}=${num(v)}`;
  return s;
}

export function pointNameOf(p) { return pointName(p.algorithm, p.mpr, p.sweep || {}); }

// The inverse of pointName: {algorithm, mpr, sweep} or null when malformed.
export function parsePointName(text) {
  const parts = String(text || '').split('@');
  if (parts.length < 2 || !parts[0]) return null;
  const mpr = Number(parts[1]);
  if (parts[1] === '' || !Number.isFinite(mpr)) return null;
  const sweep = {};
  for (const kv of parts.slice(2)) {
    const eq = kv.indexOf('=');
    const v = Number(kv.slice(eq + 1));
    if (eq <= 0 || kv.slice(eq + 1) === '' || !Number.isFinite(v)) return null;
    sweep[kv.slice(0, eq)] = v;
  }
  return { algorithm: parts[0], mpr, sweep };
}

// True when point p sits at `mpr` and at every value of `fixed` ({key: value}).
export function pointAt(p, { algorithm, mpr, fixed = {} } = {}) {
  if (algorithm !== undefined && p.algorithm !== algorithm) return false;
  if (mpr !== undefined && mpr !== null && !sameMpr(p.mpr, mpr)) return false;
  for (const [k, v] of Object.entries(fixed)) if (!p.sweep || !sameMpr(p.sweep[k], v)) return false;
  return true;
}

// The measures a sweep view offers. `pairedMetric`: the metric of /compare and
// /differences (null: the server does not pair it, no difference mode).
const SUMMARY_MEASURES = [
  { key: 'crash_rate', label: 'crash rate', axis: 'crash rate (crashes per follower and iteration)', format: '.5f',
    pairedMetric: 'crash_rate', of: (p) => ({ value: p.crash_rate, lo: ci(p.crash_rate_ci95, 0), hi: ci(p.crash_rate_ci95, 1) }) },
  { key: 'any_crash_probability', label: 'P(any crash)', axis: 'probability of any crash per iteration', format: '.4f',
    pairedMetric: 'any_crash_probability', of: (p) => ({ value: p.any_crash_probability, lo: null, hi: null }) },
  { key: 'mean_energy_loss_per_iteration_kj', label: 'energy loss', axis: 'mean energy loss per iteration (kJ)', format: '.3f',
    pairedMetric: 'mean_energy_loss_per_iteration_kj', of: (p) => ({ value: p.mean_energy_loss_per_iteration_kj, lo: null, hi: null }) },
  { key: 'energy_loss_per_crash_kj', label: 'energy loss per crash', axis: 'mean energy loss per crash (kJ)', format: '.3f',
    pairedMetric: 'energy_loss_per_crash_kj', of: (p) => ({ value: p.energy_loss_per_crash_kj ? p.energy_loss_per_crash_kj.mean : null, lo: null, hi: null }) },
];

export const SWEEP_MEASURES = [
  ...SUMMARY_MEASURES,
  ...SSM_MEASURES.map((m) => ({
    key: `ssm.${m.key}`, label: m.label, axis: m.axis, format: '.4f', pairedMetric: null,
    of: (p) => {
      const s = p.ssm && p.ssm.status !== 'not_recorded' ? p.ssm[m.key] : null;
      return { value: s && s.mean !== undefined ? s.mean : null, lo: ci(s && s.ci95, 0), hi: ci(s && s.ci95, 1) };
    },
  })),
];

export function sweepMeasure(key) {
  return SWEEP_MEASURES.find((m) => m.key === key) || SWEEP_MEASURES[0];
}

// The measures that have a value at some point of the summary (the safety
// measures only in summary/2 with recorded points).
export function availableMeasures(summary) {
  const points = (summary && summary.points) || [];
  return SWEEP_MEASURES.filter((m) => m.key === 'crash_rate' || points.some((p) => {
    const v = m.of(p).value;
    return v !== null && v !== undefined;
  }));
}

// One value of `measure` at point p: {value, lo, hi, ci_width} (nulls when absent).
export function measureAt(p, measureKey) {
  const r = sweepMeasure(measureKey).of(p);
  const value = r.value === undefined ? null : r.value;
  const width = r.lo !== null && r.hi !== null ? r.hi - r.lo : null;
  return { value, lo: r.lo, hi: r.hi, ci_width: width };
}
