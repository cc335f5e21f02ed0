// The tornado chart of a sensitivity document (platoonlab.sensitivity/1, as
// `platoonlab sensitivity` writes it and GET /api/v1/studies/{id}/sensitivity
// answers it; docs/model.md, "Sensitivity"): per parameter, the paired change
// of one measure when the parameter moves down and up one step, with its 95 %
// interval; the parameters with the largest change on top; a one-sided
// parameter (a step that would leave its range) is marked.

import { formatNumber } from '../format.js';
import { base } from './base.js';

export const TORNADO_MEASURES = [
  { key: 'crash_rate', label: 'crash rate', axis: 'change of the crash rate (crashes per follower and iteration)', format: '.5f' },
  { key: 'mean_energy_loss_per_iteration_kj', label: 'energy loss', axis: 'change of the energy loss per iteration (kJ)', format: '.3f' },
];

function measureInfo(key) {
  return TORNADO_MEASURES.find((m) => m.key === key) || TORNADO_MEASURES[0];
}

// A parameter's label: its key, "(one-sided)" when a side is missing.
export function parameterLabel(p) {
  return p.one_sided ? `${p.key} (one-sided)` : p.key;
}

// One row per parameter and direction that was moved: {key, label, direction,
// moved (the moved value), base, difference, lo, hi, p, n, one_sided, note,
// rank (0 = the largest |change| of either side)}.
export function tornadoRows(doc, measureKey) {
  const params = (doc && doc.parameters) || [];
  const reach = (p) => Math.max(0, ...['down', 'up'].map((d) => {
    const m = p[d] && p[d][measureKey];
    return m && typeof m.difference === 'number' ? Math.abs(m.difference) : 0;
  }));
  const order = [...params].sort((a, b) => reach(b) - reach(a) || (a.key < b.key ? -1 : 1));
  const rows = [];
  order.forEach((p, rank) => {
    for (const direction of ['down', 'up']) {
      const side = p[direction];
      const m = side && side[measureKey];
      if (!m || typeof m.difference !== 'number') continue;
      rows.push({
        key: p.key, label: parameterLabel(p), direction, rank,
        moved: side.value, base: p.base, unit: p.unit || '',
        step: `${direction === 'down' ? '−' : '+'} to ${formatNumber(side.value)}${p.unit ? ` ${p.unit}` : ''}`,
        difference: m.difference, lo: Array.isArray(m.ci95) ? m.ci95[0] : null, hi: Array.isArray(m.ci95) ? m.ci95[1] : null,
        p: m.p ?? null, n: m.n ?? null, one_sided: !!p.one_sided, note: p.note || '',
      });
    }
  });
  return rows;
}

// The parameters' labels, largest change first (the y axis' order).
export function tornadoOrder(rows) {
  const out = [];
  for (const r of [...rows].sort((a, b) => a.rank - b.rank)) if (!out.includes(r.label)) out.push(r.label);
  return out;
}

export function tornadoSpec(doc, measureKey) {
  const info = measureInfo(measureKey);
  const rows = tornadoRows(doc, measureKey);
  const order = tornadoOrder(rows);
  const y = { field: 'label', type: 'nominal', title: null, sort: order, axis: { labelLimit: 320 } };
  const yOffset = { field: 'direction', type: 'nominal', sort: ['down', 'up'] };
  const where = doc ? `${doc.algorithm} at MPR ${formatNumber(doc.mpr)}, ${doc.iterations} iterations` : '';
  return {
    ...base(`Sensitivity of the ${info.label}: ${where}`,
      `Paired change of the ${info.label} when each parameter moves one step down and up (same platoons), 95 % intervals; one-sided parameters are marked`),
    height: Math.max(120, 34 * order.length),
    data: { values: rows },
    layer: [
      {
        mark: { type: 'bar' },
        encoding: {
          y, yOffset,
          x: { field: 'difference', type: 'quantitative', title: info.axis },
          color: { field: 'direction', type: 'nominal', title: 'step', sort: ['down', 'up'],
            scale: { domain: ['down', 'up'], range: ['#0072B2', '#D55E00'] } },
          strokeDash: { condition: { test: 'datum.one_sided', value: [4, 2] }, value: [] },
          stroke: { condition: { test: 'datum.one_sided', value: '#000' }, value: null },
          tooltip: [{ field: 'key', title: 'parameter' }, { field: 'direction', title: 'step' }, { field: 'step', title: 'moved' },
            { field: 'base', title: 'base value' }, { field: 'difference', title: 'change', format: info.format },
            { field: 'lo', title: 'CI95 low', format: info.format }, { field: 'hi', title: 'CI95 high', format: info.format },
            { field: 'p', format: '.3g' }, { field: 'n' }, { field: 'note' }],
        },
      },
      {
        mark: { type: 'rule', color: '#333' },
        transform: [{ filter: 'datum.lo !== null && datum.hi !== null' }],
        encoding: { y, yOffset, x: { field: 'lo', type: 'quantitative' }, x2: { field: 'hi' } },
      },
      {
        mark: { type: 'rule', color: '#666' },
        data: { values: [{ zero: 0 }] },
        encoding: { x: { field: 'zero', type: 'quantitative' } },
      },
    ],
  };
}
