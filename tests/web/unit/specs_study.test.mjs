// web/js/specs/study.js: the study view's Vega-Lite specs and their rows.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { crashByCarRows, crashByCarSpec, crashLocationRows, crashLocationSpec, crashRateSpec, energySpec, histogramRows, histogramSpec, metricRows } from '../../../web/js/specs/study.js';
import { point, summary } from './fixtures.mjs';

test('crashByCarSpec has one row per car and MPR of the chosen algorithm', () => {
  const s = summary(['SD', 'DB'], [0, 0.5, 1]);
  const rows = crashByCarRows(s, 'SD');
  assert.equal(rows.length, 30);
  assert.deepEqual([...new Set(rows.map((r) => r.mpr))], ['0', '0.5', '1']);
  assert.equal(rows[0].car, 2);
  assert.equal(rows[0].probability, 10 / 100);
  const spec = crashByCarSpec(s, 'DB');
  assert.equal(spec.data.values.length, 30);
  assert.deepEqual(spec.encoding.color.sort, ['0', '0.5', '1']);
  assert.match(spec.title, /^DB/);
});

test('metricRows and crashRateSpec: one series per algorithm, CI as the band, nulls dropped', () => {
  const s = summary(['SD', 'DB'], [0, 0.5]);
  s.points[1].crash_rate = null;
  s.points[1].crash_rate_ci95 = null;
  const rows = metricRows(s, 'crash_rate');
  assert.equal(rows.length, 4);
  assert.deepEqual(rows.map((r) => `${r.series}@${r.mpr}`), ['DB@0', 'DB@0.5', 'SD@0', 'SD@0.5']);
  const spec = crashRateSpec(s);
  assert.equal(spec.data.values.length, 3);
  const [band, line] = spec.layer;
  assert.equal(band.mark.type, 'area');
  assert.equal(band.encoding.y.field, 'lo');
  assert.equal(band.encoding.y2.field, 'hi');
  assert.equal(line.encoding.y.field, 'value');
  const sd0 = spec.data.values.find((r) => r.series === 'SD' && r.mpr === 0);
  assert.deepEqual([sd0.lo, sd0.hi], s.points[0].crash_rate_ci95);
});

test('energySpec plots the mean energy loss per iteration', () => {
  const s = summary(['SD'], [0, 1]);
  const spec = energySpec(s);
  assert.deepEqual(spec.data.values.map((r) => r.value), s.points.map((p) => p.mean_energy_loss_per_iteration_kj));
  assert.deepEqual(metricRows(summary(['SD'], [0], {}), 'energy_per_crash').map((r) => r.value), [20]);
});

test('histogramRows: one bar per bin and algorithm, trailing empty bins left out', () => {
  const s = { points: [point('SD', 0.5, { hist: [5, 0, 1, 0] }), point('DB', 0.5, { hist: [3, 2, 0, 0] }), point('SD', 0, { hist: [1, 1, 1, 1] })] };
  const rows = histogramRows(s, 0.5000000000000001);
  assert.equal(rows.length, 6); // bins 0..2 for two algorithms; bin 3 is empty everywhere
  assert.deepEqual(rows.filter((r) => r.algorithm === 'SD').map((r) => r.count), [5, 0, 1]);
  assert.equal(rows[0].label, '0–20');
  assert.equal(rows.find((r) => r.algorithm === 'SD' && r.bin === 0).share, 5 / 6);
  const spec = histogramSpec(s, 0.5);
  assert.equal(spec.encoding.xOffset.field, 'algorithm');
  assert.deepEqual(spec.encoding.x.sort, ['0–20', '20–40', '40–60']);
  assert.equal(histogramRows({ points: [point('SD', 1, { hist: [0, 0, 0, 0] })] }, 1).length, 1);
});

test('crashLocationRows: every car of every algorithm at the chosen MPR', () => {
  const s = summary(['SD', 'DB', 'SMC'], [0.2, 0.8]);
  const rows = crashLocationRows(s, 0.8);
  assert.equal(rows.length, 30);
  assert.deepEqual([...new Set(rows.map((r) => r.series))], ['SD', 'DB', 'SMC']);
  const spec = crashLocationSpec(s, 0.8);
  assert.equal(spec.layer[0].mark.type, 'bar');
  assert.equal(spec.layer[1].mark.type, 'rule');
  assert.match(spec.title, /MPR 0\.8/);
});
