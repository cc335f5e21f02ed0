// Vega-Lite specs of the compare view (views/compare.js): the study view's crash
// rate, energy loss and crash location figures, one series per study and algorithm
// ("label · algorithm"; colour names the algorithm, line style or shade the study).

import { formatMpr } from '../format.js';
import { metricRows, crashRateSpecFromRows, energySpecFromRows, crashLocationRows, crashLocationSpecFromRows } from './study.js';
import { ssmRows, ssmSpecFromRows, ssmByCarRows, ssmByCarSpecFromRows, measureInfo } from './ssm.js';

// [{label, summary}] -> one summary-like object whose series are "label · algorithm".
export function compareRows(entries, metric) {
  const rows = [];
  for (const { label, summary } of entries) {
    rows.push(...metricRows(summary, metric, (p) => `${label} · ${p.algorithm}`).map((r) => ({ ...r, study: label })));
  }
  return rows;
}

export function compareCrashRateSpec(entries) {
  return crashRateSpecFromRows(compareRows(entries, 'crash_rate'), 'Average crash rate vs MPR (compared)');
}

export function compareEnergySpec(entries) {
  return energySpecFromRows(compareRows(entries, 'energy'), 'Energy loss vs MPR (compared)');
}

export function compareLocationSpec(entries, mpr) {
  const rows = [];
  for (const { label, summary } of entries) {
    rows.push(...crashLocationRows(summary, mpr, (p) => `${label} · ${p.algorithm}`).map((r) => ({ ...r, study: label })));
  }
  return crashLocationSpecFromRows(rows, mpr, `Crash location at MPR ${formatMpr(mpr)} (compared)`);
}

// A surrogate safety measure vs MPR, the studies overlaid (summary/2).
export function compareSsmSpec(entries, key) {
  const rows = [];
  for (const { label, summary } of entries) {
    rows.push(...ssmRows(summary, key, (p) => `${label} · ${p.algorithm}`).map((r) => ({ ...r, study: label })));
  }
  return ssmSpecFromRows(rows, key, `${measureInfo(key).label} vs MPR (compared)`);
}

export function compareSsmByCarSpec(entries, mpr, key) {
  const rows = [];
  for (const { label, summary } of entries) {
    rows.push(...ssmByCarRows(summary, mpr, key, (p) => `${label} · ${p.algorithm}`).map((r) => ({ ...r, study: label })));
  }
  return ssmByCarSpecFromRows(rows, mpr, key, `${measureInfo(key).label} by car position at MPR ${formatMpr(mpr)} (compared)`);
}
