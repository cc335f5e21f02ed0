// Vega-Lite specs of the surrogate safety measures (summary/2, docs/summary.md):
// each measure's mean vs MPR with its 95 % CI band, one line per algorithm (or
// per study and algorithm in the compare view), and the crash measures by car
// position at one MPR. A point whose records were stored before the measures
// existed (ssm.status "not_recorded") has no value and draws nothing.

import { formatMpr, sameMpr } from '../format.js';
import { ci } from '../summary.js';
import { base } from './base.js';
import { seriesStyle } from './study.js';

// Every measure of a point's "ssm": its key, axis title and what it averages.
export const SSM_MEASURES = [
  { key: 'tet_s', label: 'TET', axis: 'TET: time exposed, TTC ≤ TTC* (s)', per: 'iteration' },
  { key: 'tit_s2', label: 'TIT', axis: 'TIT: time-integrated TTC deficit (s²)', per: 'iteration' },
  { key: 'drac_max_mps2', label: 'DRAC max', axis: 'largest DRAC (m/s²)', per: 'iteration' },
  { key: 'mttc_min_s', label: 'MTTC min', axis: 'smallest MTTC (s), iterations with one', per: 'iteration' },
  { key: 'delta_v_front_mps', label: 'delta-v, struck car', axis: 'delta-v of the struck car (m/s)', per: 'crash' },
  { key: 'delta_v_rear_mps', label: 'delta-v, striking car', axis: 'delta-v of the striking car (m/s)', per: 'crash' },
  { key: 'injury_risk', label: 'injury risk', axis: 'injury-risk proxy per crash', per: 'crash' },
];
export const SSM_CRASH_MEASURES = SSM_MEASURES.filter((m) => m.per === 'crash');

export function measureInfo(key) {
  return SSM_MEASURES.find((m) => m.key === key);
}

// True when some point of the summary carries the measures (summary/2, recorded).
export function hasSsm(summary) {
  return ((summary && summary.points) || []).some((p) => p.ssm && p.ssm.status !== 'not_recorded');
}

// The points whose records predate the measures ("not_recorded").
export function unrecordedPoints(summary) {
  return ((summary && summary.points) || []).filter((p) => p.ssm && p.ssm.status === 'not_recorded');
}

function measureRow(m) {
  return {
    value: m && m.mean !== undefined ? m.mean : null, lo: ci(m && m.ci95, 0), hi: ci(m && m.ci95, 1),
    median: m ? m.median ?? null : null, p95: m ? m.p95 ?? null : null, n: m ? m.n ?? 0 : 0,
  };
}

// One row per point: the mean of measure `key` with its CI.
export function ssmRows(summary, key, seriesOf = (p) => p.algorithm) {
  const rows = [];
  for (const p of (summary && summary.points) || []) {
    if (!p.ssm) continue;
    rows.push({ series: seriesOf(p), algorithm: p.algorithm, mpr: p.mpr, ...measureRow(p.ssm[key]) });
  }
  return rows.sort((a, b) => (a.series < b.series ? -1 : a.series > b.series ? 1 : a.mpr - b.mpr));
}

export function ssmSpecFromRows(rows, key, title) {
  const info = measureInfo(key);
  const x = { field: 'mpr', type: 'quantitative', title: 'MPR (share of ICVs among followers)', scale: { domain: [0, 1] } };
  const st = seriesStyle(rows);
  const { color } = st;
  const y = info.axis;
  return {
    ...base(title || `${info.label} vs MPR`,
      `Mean ${info.axis} per ${info.per} vs MPR, 95 % confidence band`),
    data: { values: rows.filter((r) => r.value !== null && r.value !== undefined) },
    layer: [
      {
        mark: { type: 'area', opacity: 0.2 },
        transform: [{ filter: 'datum.lo !== null && datum.hi !== null' }],
        encoding: { x, y: { field: 'lo', type: 'quantitative', title: y }, y2: { field: 'hi' }, color, ...st.detail },
      },
      {
        mark: { type: 'line', point: true },
        encoding: {
          x, y: { field: 'value', type: 'quantitative', title: y }, color, ...st.dash, ...st.shape,
          tooltip: [...st.tip, { field: 'mpr', title: 'MPR' },
            { field: 'value', title: 'mean', format: '.4f' }, { field: 'lo', title: 'CI95 low', format: '.4f' },
            { field: 'hi', title: 'CI95 high', format: '.4f' }, { field: 'median', format: '.4f' },
            { field: 'p95', format: '.4f' }, { field: 'n', title: info.per === 'crash' ? 'crashes' : 'iterations' }],
        },
      },
    ],
  };
}

export function ssmSpec(summary, key) {
  return ssmSpecFromRows(ssmRows(summary, key), key);
}

// A crash measure at each car position (the striking car) at one MPR.
export function ssmByCarRows(summary, mpr, key, seriesOf = (p) => p.algorithm) {
  const rows = [];
  for (const p of (summary && summary.points) || []) {
    if (!p.ssm || !sameMpr(p.mpr, mpr)) continue;
    for (const c of p.ssm.by_car || []) {
      const r = measureRow(c[key]);
      if (r.value === null) continue;
      rows.push({ series: seriesOf(p), algorithm: p.algorithm, car: c.car, ...r });
    }
  }
  return rows;
}

export function ssmByCarSpecFromRows(rows, mpr, key, title) {
  const info = measureInfo(key);
  const x = { field: 'car', type: 'ordinal', title: 'car (striking its predecessor)', axis: { labelAngle: 0 } };
  const xOffset = { field: 'series', type: 'nominal' };
  const st = seriesStyle(rows);
  const { color } = st;
  return {
    ...base(title || `${info.label} by car position at MPR ${formatMpr(mpr)}`,
      `Mean ${info.axis} at each car position at MPR ${formatMpr(mpr)}, by algorithm, with 95 % intervals`),
    data: { values: rows },
    layer: [
      {
        mark: { type: 'bar' },
        encoding: {
          x, xOffset, color, ...st.shade, y: { field: 'value', type: 'quantitative', title: info.axis },
          tooltip: [...st.tip, { field: 'car' }, { field: 'n', title: 'crashes' },
            { field: 'value', title: 'mean', format: '.4f' }, { field: 'lo', title: 'CI95 low', format: '.4f' },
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

export function ssmByCarSpec(summary, mpr, key) {
  return ssmByCarSpecFromRows(ssmByCarRows(summary, mpr, key), mpr, key);
}
