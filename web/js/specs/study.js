// Vega-Lite specs of the study view (views/study.js), the paper's figures from one
// summary: (a) crashes by car per MPR, (b) crash rate vs MPR with its CI band,
// (c) energy loss vs MPR, (d) energy-per-crash histograms, (e) crash location at one
// MPR. The *FromRows specs also draw rows of several studies (specs/compare.js).

import { formatMpr, formatNumber, sameMpr } from '../format.js';
import { mprsOf, ci } from '../summary.js';
import { base } from './base.js';

// (a) crash probability at each car position, one line per MPR (paper Figs. 2–5, top).
export function crashByCarRows(summary, algorithm) {
  const rows = [];
  for (const p of (summary && summary.points) || []) {
    if (p.algorithm !== algorithm) continue;
    for (const c of p.by_car || []) {
      rows.push({
        car: c.car, mpr: formatMpr(p.mpr), mpr_value: p.mpr, crashes: c.crashes,
        probability: c.probability, lo: ci(c.ci95, 0), hi: ci(c.ci95, 1),
      });
    }
  }
  return rows;
}

export function crashByCarSpec(summary, algorithm) {
  const rows = crashByCarRows(summary, algorithm);
  const order = mprsOf({ points: (summary.points || []).filter((p) => p.algorithm === algorithm) }).map(formatMpr);
  return {
    ...base(`${algorithm}: crash probability by car position`,
      `Crash probability at each car (car i = crash between car i-1 and car i) for ${algorithm}, one line per MPR`),
    data: { values: rows },
    mark: { type: 'line', point: true, strokeWidth: 1.5 },
    encoding: {
      x: { field: 'car', type: 'ordinal', title: 'car (crash with its predecessor)', axis: { labelAngle: 0 } },
      y: { field: 'probability', type: 'quantitative', title: 'crash probability per iteration' },
      color: { field: 'mpr', type: 'ordinal', title: 'MPR', sort: order, scale: { scheme: 'viridis' } },
      tooltip: [
        { field: 'mpr', title: 'MPR' }, { field: 'car' }, { field: 'crashes' },
        { field: 'probability', format: '.4f' }, { field: 'lo', title: 'CI95 low', format: '.4f' },
        { field: 'hi', title: 'CI95 high', format: '.4f' },
      ],
    },
  };
}

// Series of one metric vs MPR; `series` names the line ("SD", or "study 3 · SD").
export function metricRows(summary, metric, seriesOf = (p) => p.algorithm) {
  const rows = [];
  for (const p of (summary && summary.points) || []) {
    const r = { series: seriesOf(p), algorithm: p.algorithm, mpr: p.mpr, iterations: p.iterations };
    if (metric === 'crash_rate') {
      r.value = p.crash_rate; r.lo = ci(p.crash_rate_ci95, 0); r.hi = ci(p.crash_rate_ci95, 1);
    } else if (metric === 'energy') {
      r.value = p.mean_energy_loss_per_iteration_kj;
    } else if (metric === 'energy_per_crash') {
      r.value = p.energy_loss_per_crash_kj ? p.energy_loss_per_crash_kj.mean : null;
    } else if (metric === 'any_crash') {
      r.value = p.any_crash_probability;
    }
    rows.push(r);
  }
  return rows.sort((a, b) => (a.series < b.series ? -1 : a.series > b.series ? 1 : a.mpr - b.mpr));
}

// (b) crash rate vs MPR with the 95 % CI as a band, one line per series (Fig. 6).
// In a comparison (rows carry `study`) colour names the algorithm and the line style
// (dash, point shape, bar shade) names the study, so "one parameter changed" reads at a glance.
export function seriesStyle(rows) {
  const compared = rows.some((r) => r.study !== undefined);
  const studies = [...new Set(rows.map((r) => r.study))];
  return {
    compared,
    color: { field: compared ? 'algorithm' : 'series', type: 'nominal', title: 'algorithm' },
    dash: compared ? { strokeDash: { field: 'study', type: 'nominal', title: 'study', sort: studies } } : {},
    shape: compared ? { shape: { field: 'study', type: 'nominal', title: 'study', sort: studies } } : {},
    detail: compared ? { detail: { field: 'series', type: 'nominal' } } : {},
    shade: compared ? { opacity: { field: 'study', type: 'ordinal', title: 'study', sort: studies, scale: { range: [1, 0.45] } } } : {},
    tip: compared ? [{ field: 'study' }, { field: 'algorithm' }] : [{ field: 'series', title: 'algorithm' }],
  };
}

export function crashRateSpecFromRows(rows, title = 'Average crash rate vs MPR') {
  const x = { field: 'mpr', type: 'quantitative', title: 'MPR (share of ICVs among followers)', scale: { domain: [0, 1] } };
  const st = seriesStyle(rows);
  const { color } = st;
  return {
    ...base(title, 'Average crash rate (recorded crashes per follower and iteration) vs MPR, 95 % confidence band'),
    data: { values: rows.filter((r) => r.value !== null && r.value !== undefined) },
    layer: [
      {
        mark: { type: 'area', opacity: 0.2 },
        transform: [{ filter: 'datum.lo !== null && datum.hi !== null' }],
        encoding: { x, y: { field: 'lo', type: 'quantitative', title: 'crash rate' }, y2: { field: 'hi' }, color, ...st.detail },
      },
      {
        mark: { type: 'line', point: true },
        encoding: {
          x, y: { field: 'value', type: 'quantitative', title: 'crash rate' }, color, ...st.dash, ...st.shape,
          tooltip: [...st.tip, { field: 'mpr', title: 'MPR' },
            { field: 'value', title: 'crash rate', format: '.5f' }, { field: 'lo', title: 'CI95 low', format: '.5f' },
            { field: 'hi', title: 'CI95 high', format: '.5f' }],
        },
      },
    ],
  };
}

export function crashRateSpec(summary) {
  return crashRateSpecFromRows(metricRows(summary, 'crash_rate'));
}

// (c) mean energy loss per iteration vs MPR (the paper's "total energy loss", Fig. 7).
export function energySpecFromRows(rows, title = 'Energy loss vs MPR') {
  const st = seriesStyle(rows);
  return {
    ...base(title, 'Mean kinetic-energy loss per iteration (kJ) vs MPR, one line per algorithm'),
    data: { values: rows.filter((r) => r.value !== null && r.value !== undefined) },
    mark: { type: 'line', point: true },
    encoding: {
      x: { field: 'mpr', type: 'quantitative', title: 'MPR (share of ICVs among followers)', scale: { domain: [0, 1] } },
      y: { field: 'value', type: 'quantitative', title: 'mean energy loss per iteration (kJ)' },
      color: st.color, ...st.dash, ...st.shape,
      tooltip: [...st.tip, { field: 'mpr', title: 'MPR' },
        { field: 'value', title: 'kJ per iteration', format: '.3f' }],
    },
  };
}

export function energySpec(summary) {
  return energySpecFromRows(metricRows(summary, 'energy'));
}

// (d) histogram of energy loss per crash at one MPR, algorithms side by side (Figs. 8–10).
// Bins after the last non-empty one (of any algorithm at this MPR) are left out: the
// study's shared edges reach the worst crash of any point, most bins stay empty.
export function histogramRows(summary, mpr) {
  const rows = [];
  const here = ((summary && summary.points) || []).filter((p) => sameMpr(p.mpr, mpr) && p.energy_histogram);
  let lastBin = 0;
  for (const p of here) (p.energy_histogram.counts || []).forEach((c, i) => { if (c > 0 && i > lastBin) lastBin = i; });
  for (const p of here) {
    const { edges_kj: edges = [], counts = [] } = p.energy_histogram;
    const total = counts.reduce((s, c) => s + (c || 0), 0);
    counts.forEach((c, i) => {
      if (edges[i] === undefined || edges[i + 1] === undefined || i > lastBin) return;
      rows.push({
        algorithm: p.algorithm, bin: i, lo: edges[i], hi: edges[i + 1],
        label: `${formatNumber(edges[i], 3)}–${formatNumber(edges[i + 1], 3)}`,
        count: c, share: total > 0 ? c / total : 0,
      });
    });
  }
  return rows;
}

export function histogramSpec(summary, mpr) {
  const rows = histogramRows(summary, mpr);
  const labels = [];
  for (const r of [...rows].sort((a, b) => a.bin - b.bin)) if (!labels.includes(r.label)) labels.push(r.label);
  return {
    ...base(`Energy loss per crash at MPR ${formatMpr(mpr)}`,
      `Histogram of kinetic-energy loss per recorded crash at MPR ${formatMpr(mpr)}, algorithms side by side`),
    data: { values: rows },
    mark: { type: 'bar' },
    encoding: {
      x: { field: 'label', type: 'ordinal', sort: labels, title: 'energy loss per crash (kJ)', axis: { labelAngle: -45 } },
      xOffset: { field: 'algorithm', type: 'nominal' },
      y: { field: 'count', type: 'quantitative', title: 'crashes' },
      color: { field: 'algorithm', type: 'nominal', title: 'algorithm' },
      tooltip: [{ field: 'algorithm' }, { field: 'label', title: 'kJ' }, { field: 'count', title: 'crashes' },
        { field: 'share', title: 'share of crashes', format: '.1%' }],
    },
  };
}

// (e) crash location in the platoon by algorithm at one MPR, with Wilson CIs (Figs. 11–13).
export function crashLocationRows(summary, mpr, seriesOf = (p) => p.algorithm) {
  const rows = [];
  for (const p of (summary && summary.points) || []) {
    if (!sameMpr(p.mpr, mpr)) continue;
    for (const c of p.by_car || []) {
      rows.push({ series: seriesOf(p), algorithm: p.algorithm, car: c.car, crashes: c.crashes,
        probability: c.probability, lo: ci(c.ci95, 0), hi: ci(c.ci95, 1) });
    }
  }
  return rows;
}

export function crashLocationSpecFromRows(rows, mpr, title) {
  const x = { field: 'car', type: 'ordinal', title: 'car (crash with its predecessor)', axis: { labelAngle: 0 } };
  const xOffset = { field: 'series', type: 'nominal' };
  const st = seriesStyle(rows);
  const { color } = st;
  return {
    ...base(title || `Crash location in the platoon at MPR ${formatMpr(mpr)}`,
      `Crash probability at each car position at MPR ${formatMpr(mpr)}, by algorithm, with Wilson 95 % intervals`),
    data: { values: rows },
    layer: [
      {
        mark: { type: 'bar' },
        encoding: {
          x, xOffset, color, ...st.shade, y: { field: 'probability', type: 'quantitative', title: 'crash probability per iteration' },
          tooltip: [...st.tip, { field: 'car' }, { field: 'crashes' },
            { field: 'probability', format: '.4f' }, { field: 'lo', title: 'CI95 low', format: '.4f' },
            { field: 'hi', title: 'CI95 high', format: '.4f' }],
        },
      },
      {
        mark: { type: 'rule', color: '#333' },
        transform: [{ filter: 'datum.lo !== null && datum.hi !== null' }],
        encoding: { x, xOffset, y: { field: 'lo', type: 'quantitative' }, y2: { field: 'hi' } },
      },
    ],
  };
}

export function crashLocationSpec(summary, mpr) {
  return crashLocationSpecFromRows(crashLocationRows(summary, mpr), mpr);
}
