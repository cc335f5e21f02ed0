// Reading the summary document `platoonlab.summary/1` (docs/summary.md): the
// algorithms and MPRs it holds, the default MPRs to show, one end of a 95 % CI.
// Cars are numbered as in the paper: car 1 is the lead, a crash "at car i" is the
// pair (i-1, i).

import { sameMpr } from './format.js';

export function algorithmsOf(summary) {
  const seen = [];
  for (const p of (summary && summary.points) || []) if (!seen.includes(p.algorithm)) seen.push(p.algorithm);
  return seen;
}

export function mprsOf(summary) {
  const out = [];
  for (const p of (summary && summary.points) || []) if (!out.some((m) => sameMpr(m, p.mpr))) out.push(p.mpr);
  return out.sort((a, b) => a - b);
}

// The study's MPRs nearest the paper's typical ones (0.2, 0.5, 0.8), without repeats.
export function defaultMprChoices(mprs, targets = [0.2, 0.5, 0.8]) {
  const out = [];
  if (!mprs.length) return out;
  for (const t of targets) {
    const best = mprs.reduce((b, m) => (Math.abs(m - t) < Math.abs(b - t) ? m : b), mprs[0]);
    if (!out.some((m) => sameMpr(m, best))) out.push(best);
  }
  return out.sort((a, b) => a - b);
}

// One end (0 = low, 1 = high) of a [lo, hi] interval, or null when absent.
export function ci(arr, i) { return Array.isArray(arr) && arr[i] !== undefined ? arr[i] : null; }
