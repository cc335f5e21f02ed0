// Vega-Lite specs of a sweep study (views/sweep_section.js): a measure over one
// swept parameter, one line per algorithm with its 95 % CI band, at one MPR; a
// 2-D sweep as a heatmap of one algorithm at one MPR (the CI width on hover);
// and the heatmap of the paired differences to a baseline point
// (GET /api/v1/studies/{id}/differences), the baseline cell outlined.

import { formatMpr, formatNumber, sameMpr } from '../format.js';
import { pointAt, measureAt, sweepMeasure } from '../sweep.js';
import { base } from './base.js';

// One row per algorithm and value of `key` at `mpr` (and the `fixed` values of
// the other swept keys): {algorithm, x, value, lo, hi, ci_width, iterations}.
export function sweepLineRows(summary, measureKey, { key, mpr, fixed = {} }) {
  const rows = [];
  for (const p of (summary && summary.points) || []) {
    if (!pointAt(p, { mpr, fixed }) || !p.sweep || typeof p.sweep[key] !== 'number') continue;
    const m = measureAt(p, measureKey);
    rows.push({ algorithm: p.algorithm, x: p.sweep[key], iterations: p.iterations, ...m });
  }
  return rows.sort((a, b) => (a.algorithm < b.algorithm ? -1 : a.algorithm > b.algorithm ? 1 : a.x - b.x));
}

export function sweepLinesSpec(summary, measureKey, { key, mpr, fixed = {} }) {
  const info = sweepMeasure(measureKey);
  const rows = sweepLineRows(summary, measureKey, { key, mpr, fixed }).filter((r) => r.value !== null);
  const x = { field: 'x', type: 'quantitative', title: key, scale: { zero: false } };
  const color = { field: 'algorithm', type: 'nominal', title: 'algorithm' };
  const at = [`MPR ${formatMpr(mpr)}`, ...Object.entries(fixed).map(([k, v]) => `${k} = ${formatNumber(v)}`)].join(', ');
  return {
    ...base(`${info.label} vs ${key} at ${at}`,
      `${info.label} over the swept ${key} at ${at}, one line per algorithm, 95 % confidence band where the summary has one`),
    data: { values: rows },
    layer: [
      {
        mark: { type: 'area', opacity: 0.2 },
        transform: [{ filter: 'datum.lo !== null && datum.hi !== null' }],
        encoding: { x, y: { field: 'lo', type: 'quantitative', title: info.axis }, y2: { field: 'hi' }, color },
      },
      {
        mark: { type: 'line', point: true },
        encoding: {
          x, y: { field: 'value', type: 'quantitative', title: info.axis }, color,
          tooltip: [{ field: 'algorithm' }, { field: 'x', title: key },
            { field: 'value', title: info.label, format: info.format },
            { field: 'lo', title: 'CI95 low', format: info.format }, { field: 'hi', title: 'CI95 high', format: info.format },
            { field: 'iterations' }],
        },
      },
    ],
  };
}

// One row per cell of the (xKey, yKey) grid of one algorithm at one MPR.
export function heatmapRows(summary, measureKey, { algorithm, mpr, xKey, yKey }) {
  const rows = [];
  for (const p of (summary && summary.points) || []) {
    if (!pointAt(p, { algorithm, mpr }) || !p.sweep) continue;
    const m = measureAt(p, measureKey);
    rows.push({ x: p.sweep[xKey], y: p.sweep[yKey], iterations: p.iterations, ...m,
      label: m.value === null ? '—' : formatNumber(m.value, 3) });
  }
  return rows;
}

// `dark` on the rows whose cell colour is dark: the low end of viridis
// (sequential) or both ends of a diverging scale around 0.
function markDark(rows, diverging) {
  const vals = rows.map((r) => r.value).filter((v) => typeof v === 'number');
  const lo = Math.min(...vals);
  const hi = Math.max(...vals);
  const extent = Math.max(...vals.map(Math.abs));
  for (const r of rows) {
    if (typeof r.value !== 'number') { r.dark = false; continue; }
    r.dark = diverging ? extent > 0 && Math.abs(r.value) / extent > 0.6 : hi > lo && (r.value - lo) / (hi - lo) < 0.45;
  }
  return rows;
}

// Numbers in the cells while they fit (up to 12 columns); the tooltip always.
const MAX_LABELLED_COLUMNS = 12;
function labelled(rows) { return new Set(rows.map((r) => r.x)).size <= MAX_LABELLED_COLUMNS; }

// The grid's axes: ordinal, the values in ascending order (y upwards).
function gridEncoding(rows, xKey, yKey) {
  const xs = [...new Set(rows.map((r) => r.x))].sort((a, b) => a - b);
  const ys = [...new Set(rows.map((r) => r.y))].sort((a, b) => b - a);
  return {
    x: { field: 'x', type: 'ordinal', title: xKey, sort: xs, axis: { labelAngle: 0 } },
    y: { field: 'y', type: 'ordinal', title: yKey, sort: ys },
  };
}

// The cells' numbers, with the cells' tooltip (the text covers the cell's middle),
// white on the dark cells (`dark`, set by markDark).
function textLayer(xy, tooltip) {
  return {
    mark: { type: 'text', fontSize: 11 },
    encoding: { ...xy, text: { field: 'label' }, color: { condition: { test: 'datum.dark', value: '#fff' }, value: '#111' }, tooltip },
  };
}

export function heatmapSpec(summary, measureKey, { algorithm, mpr, xKey, yKey }) {
  const info = sweepMeasure(measureKey);
  const rows = markDark(heatmapRows(summary, measureKey, { algorithm, mpr, xKey, yKey }), false);
  const xy = gridEncoding(rows, xKey, yKey);
  const tooltip = [{ field: 'x', title: xKey }, { field: 'y', title: yKey },
    { field: 'value', title: info.label, format: info.format },
    { field: 'lo', title: 'CI95 low', format: info.format }, { field: 'hi', title: 'CI95 high', format: info.format },
    { field: 'ci_width', title: 'CI95 width', format: info.format }, { field: 'iterations' }];
  return {
    ...base(`${algorithm}: ${info.label} at MPR ${formatMpr(mpr)}`,
      `${info.label} of ${algorithm} at MPR ${formatMpr(mpr)} over ${xKey} and ${yKey}, one cell per sweep point; the CI width on hover`),
    height: Math.max(160, 40 * new Set(rows.map((r) => r.y)).size),
    data: { values: rows },
    layer: [
      {
        mark: { type: 'rect' },
        encoding: {
          ...xy,
          color: { field: 'value', type: 'quantitative', title: info.label, scale: { scheme: 'viridis' } },
          tooltip,
        },
      },
      ...(labelled(rows) ? [textLayer(xy, tooltip)] : []),
    ],
  };
}

// The /differences document's points of one algorithm at one MPR as cells:
// {x, y, value (point - baseline), lo, hi, ci_width, p, n, baseline}; the
// baseline cell is the one at `baseline` ({x, y}) when given.
export function differenceRows(doc, { algorithm, mpr, xKey, yKey, baseline = null }) {
  const rows = [];
  for (const p of (doc && doc.points) || []) {
    if (p.algorithm !== algorithm || !sameMpr(p.mpr, mpr) || !p.sweep) continue;
    const lo = Array.isArray(p.ci95) ? p.ci95[0] : null;
    const hi = Array.isArray(p.ci95) ? p.ci95[1] : null;
    rows.push({
      x: p.sweep[xKey], y: p.sweep[yKey], point: p.point, value: p.difference, lo, hi,
      ci_width: lo !== null && hi !== null ? hi - lo : null, p: p.p, n: p.n,
      baseline: baseline ? sameMpr(p.sweep[xKey], baseline.x) && sameMpr(p.sweep[yKey], baseline.y) : p.point === doc.baseline,
      label: p.difference === null ? '—' : formatNumber(p.difference, 3),
    });
  }
  return rows;
}

export function differenceHeatmapSpec(doc, { algorithm, mpr, xKey, yKey, measureKey, baseline = null }) {
  const info = sweepMeasure(measureKey);
  const rows = markDark(differenceRows(doc, { algorithm, mpr, xKey, yKey, baseline }), true);
  const xy = gridEncoding(rows, xKey, yKey);
  const extent = Math.max(1e-12, ...rows.map((r) => Math.abs(r.value || 0)));
  const tooltip = [{ field: 'x', title: xKey }, { field: 'y', title: yKey },
    { field: 'value', title: 'difference', format: info.format },
    { field: 'lo', title: 'CI95 low', format: info.format }, { field: 'hi', title: 'CI95 high', format: info.format },
    { field: 'ci_width', title: 'CI95 width', format: info.format }, { field: 'p', format: '.3g' }, { field: 'n' }];
  return {
    ...base(`${algorithm}: ${info.label} − baseline at MPR ${formatMpr(mpr)}`,
      `Paired difference of ${info.label} to the baseline point ${doc.baseline} (same platoons), one cell per sweep point; the CI and p on hover`),
    height: Math.max(160, 40 * new Set(rows.map((r) => r.y)).size),
    data: { values: rows },
    layer: [
      {
        mark: { type: 'rect' },
        encoding: {
          ...xy,
          color: { field: 'value', type: 'quantitative', title: `${info.label} − baseline`,
            scale: { scheme: 'blueorange', domain: [-extent, extent] } },
          tooltip,
        },
      },
      {
        mark: { type: 'rect', fill: null, stroke: '#000', strokeWidth: 2.5 },
        transform: [{ filter: 'datum.baseline' }],
        encoding: xy,
      },
      ...(labelled(rows) ? [textLayer(xy, tooltip)] : []),
    ],
  };
}
