// The compare view's (views/compare.js) studies side by side, without the charts:
// a unique label per study and the parameters in which the studies differ.

import { flattenConfig, configValueText } from './tables.js';

// Label of a study in a comparison: its name, made unique with the id when needed.
export function studyLabels(studies) {
  const names = studies.map((s) => s.name || `study ${s.id}`);
  return studies.map((s, i) => (names.filter((n) => n === names[i]).length > 1 ? `${names[i]} (#${s.id})` : names[i]));
}

// Keys of the resolved config (and seed) whose values differ between the studies.
export function configDifferences(studies) {
  const flat = studies.map((s) => new Map(flattenConfig({ seed: s.seed ?? s.summary?.seed, ...(s.config || s.summary?.config || {}) })));
  const keys = new Set();
  for (const m of flat) for (const k of m.keys()) keys.add(k);
  const diffs = [];
  for (const k of [...keys].sort()) {
    const vals = flat.map((m) => (m.has(k) ? configValueText(m.get(k)) : '—'));
    if (new Set(vals).size > 1) diffs.push({ key: k, values: vals });
  }
  return diffs;
}
