// web/js/sweep.js and web/js/specs/sweep.js: a sweep study's keys and point
// names, the lines over a swept parameter (one per algorithm with its CI band,
// at one MPR), the 2-D heatmap (one cell per sweep point, the CI width in the
// row) and the paired-difference heatmap from a /differences document; every
// spec rendered headless with the pinned vega-lite and vega.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { sweepKeysOf, sweepValuesOf, pointName, pointNameOf, parsePointName, availableMeasures, measureAt } from '../../../web/js/sweep.js';
import { sweepLineRows, sweepLinesSpec, heatmapRows, heatmapSpec, differenceRows, differenceHeatmapSpec } from '../../../web/js/specs/sweep.js';
import { sweepSummary } from './sweep_fixtures.mjs';
import { renderMarks } from './render.mjs';

const RT = 'hv.reaction_time_s.mean';
const DELAY = 'icv.comm_delay_steps';

test('sweep keys, values and point names as /compare takes them', () => {
  const s = sweepSummary(['SD'], [0.5], [{ key: RT, values: [1.2, 0.8] }, { key: DELAY, values: [0, 2] }]);
  assert.deepEqual(sweepKeysOf(s), [RT, DELAY]);
  assert.deepEqual(sweepValuesOf(s, RT), [0.8, 1.2]);
  assert.equal(pointName('SD', 0.5, { [RT]: 1.2, [DELAY]: 2 }), `SD@0.5@${RT}=1.2@${DELAY}=2`);
  assert.equal(pointNameOf(s.points[0]), `SD@0.5@${RT}=1.2@${DELAY}=0`);
  assert.equal(pointName('DB', 0.30000000000000004), 'DB@0.30000000000000004');
  assert.deepEqual(parsePointName(`SD@0.5@${RT}=1.2`), { algorithm: 'SD', mpr: 0.5, sweep: { [RT]: 1.2 } });
  assert.equal(parsePointName('SD'), null);
  assert.equal(parsePointName(`SD@0.5@${RT}=`), null);
  assert.deepEqual(sweepKeysOf({ points: [{ algorithm: 'SD', mpr: 0 }] }), []);
});

test('measures: the safety measures only with summary/2, the CI width of a point', () => {
  const s1 = sweepSummary(['SD'], [0.5], [{ key: RT, values: [1] }]);
  const s2 = sweepSummary(['SD'], [0.5], [{ key: RT, values: [1] }], { schema: 2 });
  assert.ok(!availableMeasures(s1).some((m) => m.key.startsWith('ssm.')));
  assert.ok(availableMeasures(s2).some((m) => m.key === 'ssm.tet_s'));
  const p = s2.points[0];
  const m = measureAt(p, 'crash_rate');
  assert.equal(m.value, p.crash_rate);
  assert.equal(m.ci_width, p.crash_rate_ci95[1] - p.crash_rate_ci95[0]);
  assert.equal(measureAt(p, 'ssm.tet_s').value, p.ssm.tet_s.mean);
  assert.equal(measureAt(p, 'mean_energy_loss_per_iteration_kj').ci_width, null);
});

test('1-D sweep: one line and one CI band per algorithm over the swept values, at the chosen MPR', async () => {
  const values = [0.8, 1, 1.2, 1.4];
  const s = sweepSummary(['SD', 'DB', 'TKED'], [0, 0.5], [{ key: RT, values }]);
  const rows = sweepLineRows(s, 'crash_rate', { key: RT, mpr: 0.5 });
  assert.equal(rows.length, 12);
  const p = s.points.find((q) => q.algorithm === 'DB' && q.mpr === 0.5 && q.sweep[RT] === 1.2);
  const r = rows.find((q) => q.algorithm === 'DB' && q.x === 1.2);
  assert.equal(r.value, p.crash_rate);
  assert.equal(r.lo, p.crash_rate_ci95[0]);
  assert.equal(r.hi, p.crash_rate_ci95[1]);
  // another MPR gives other numbers
  assert.notEqual(sweepLineRows(s, 'crash_rate', { key: RT, mpr: 0 }).find((q) => q.algorithm === 'DB' && q.x === 1.2).value, r.value);
  const spec = sweepLinesSpec(s, 'crash_rate', { key: RT, mpr: 0.5 });
  assert.match(spec.title, /MPR 0\.5/);
  const { counts } = await renderMarks(spec);
  assert.equal(counts.line, 3);
  assert.equal(counts.area, 3);
  assert.equal(counts.symbol, 12);
  // energy has no CI in the summary: lines, no band
  const e = await renderMarks(sweepLinesSpec(s, 'mean_energy_loss_per_iteration_kj', { key: RT, mpr: 0.5 }));
  assert.equal(e.counts.line, 3);
  assert.ok(!e.counts.area);
});

test('2-D sweep: one heatmap cell per sweep point of one algorithm at one MPR, CI width in the tooltip', async () => {
  const s = sweepSummary(['SD', 'DB'], [0.5], [{ key: RT, values: [0.8, 1.2, 1.6] }, { key: DELAY, values: [0, 1, 2, 5] }], { schema: 2 });
  const rows = heatmapRows(s, 'crash_rate', { algorithm: 'DB', mpr: 0.5, xKey: RT, yKey: DELAY });
  assert.equal(rows.length, 12);
  const p = s.points.find((q) => q.algorithm === 'DB' && q.sweep[RT] === 1.6 && q.sweep[DELAY] === 2);
  const cell = rows.find((q) => q.x === 1.6 && q.y === 2);
  assert.equal(cell.value, p.crash_rate);
  assert.equal(cell.ci_width, p.crash_rate_ci95[1] - p.crash_rate_ci95[0]);
  const spec = heatmapSpec(s, 'crash_rate', { algorithm: 'DB', mpr: 0.5, xKey: RT, yKey: DELAY });
  assert.ok(spec.layer[0].encoding.tooltip.some((t) => t.field === 'ci_width'));
  const { counts, svg } = await renderMarks(spec);
  assert.equal(counts.rect, 12);
  assert.equal(counts.text, 12);
  assert.ok(svg.includes(RT) && svg.includes(DELAY));
  // a safety measure of summary/2
  const t = await renderMarks(heatmapSpec(s, 'ssm.tit_s2', { algorithm: 'SD', mpr: 0.5, xKey: RT, yKey: DELAY }));
  assert.equal(t.counts.rect, 12);
});

test('difference mode: the /differences points as cells, the baseline outlined, a diverging scale around 0', async () => {
  const points = [];
  for (const rt of [0.8, 1.2]) {
    for (const d of [0, 1, 2]) {
      const diff = (rt - 0.8) * 0.1 + d * 0.01;
      points.push({ point: `SD@0.5@${RT}=${rt}@${DELAY}=${d}`, algorithm: 'SD', mpr: 0.5, sweep: { [RT]: rt, [DELAY]: d },
        n: 40, difference: diff, ci95: [diff - 0.005, diff + 0.005], p: 0.01 });
    }
  }
  points.push({ point: 'DB@0.5@x', algorithm: 'DB', mpr: 0.5, sweep: { [RT]: 0.8, [DELAY]: 0 }, n: 40, difference: 1, ci95: [0.9, 1.1], p: 0 });
  const doc = { baseline: `SD@0.5@${RT}=0.8@${DELAY}=0`, metric: 'crash_rate', points };
  const rows = differenceRows(doc, { algorithm: 'SD', mpr: 0.5, xKey: RT, yKey: DELAY });
  assert.equal(rows.length, 6);
  assert.equal(rows.filter((r) => r.baseline).length, 1);
  assert.ok(rows.find((r) => r.baseline).x === 0.8);
  const c = rows.find((r) => r.x === 1.2 && r.y === 2);
  assert.ok(Math.abs(c.value - (0.04 + 0.02)) < 1e-12);
  assert.ok(Math.abs(c.ci_width - 0.01) < 1e-12);
  // the baseline named by its values (the server's spelling may differ)
  const other = differenceRows({ ...doc, baseline: 'x' }, { algorithm: 'SD', mpr: 0.5, xKey: RT, yKey: DELAY, baseline: { x: 1.2, y: 1 } });
  assert.deepEqual(other.filter((r) => r.baseline).map((r) => [r.x, r.y]), [[1.2, 1]]);
  const spec = differenceHeatmapSpec(doc, { algorithm: 'SD', mpr: 0.5, xKey: RT, yKey: DELAY, measureKey: 'crash_rate' });
  const dom = spec.layer[0].encoding.color.scale.domain;
  assert.ok(Math.abs(dom[0] + dom[1]) < 1e-15 && dom[1] >= 0.06);
  const { counts } = await renderMarks(spec);
  assert.equal(counts.rect, 7); // six cells and the baseline's outline
  assert.equal(counts.text, 6);
});

test('a wide 2-D sweep (20 x 20) draws every cell, its numbers only on hover', async () => {
  const values = Array.from({ length: 20 }, (_, i) => 0.5 + i * 0.1);
  const s = sweepSummary(['SD'], [0.5], [{ key: RT, values }, { key: DELAY, values: values.map((v) => v * 2) }]);
  const { counts } = await renderMarks(heatmapSpec(s, 'crash_rate', { algorithm: 'SD', mpr: 0.5, xKey: RT, yKey: DELAY }));
  assert.equal(counts.rect, 400);
  assert.ok(!counts.text);
});
