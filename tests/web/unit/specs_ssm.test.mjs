// web/js/specs/ssm.js and the summary/2 columns of web/js/tables.js: each
// surrogate safety measure vs MPR (a line and a CI band per algorithm), by car
// position, overlaid in the compare view; points stored before the measures
// draw nothing; rendered headless with the pinned vega-lite and vega.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { SSM_MEASURES, ssmRows, ssmSpec, ssmByCarRows, ssmByCarSpec, hasSsm, unrecordedPoints } from '../../../web/js/specs/ssm.js';
import { compareSsmSpec, compareSsmByCarSpec } from '../../../web/js/specs/compare.js';
import { summaryTable } from '../../../web/js/tables.js';
import { summary, summary2, ssmOf } from './fixtures.mjs';
import { renderMarks } from './render.mjs';

const marks = async (spec) => (await renderMarks(spec)).counts;

test('every measure vs MPR: the mean and its CI per point, a line and a band per algorithm', async () => {
  const s = summary2(['SD', 'DB', 'TKED'], [0, 0.5, 1]);
  assert.ok(hasSsm(s));
  assert.equal(SSM_MEASURES.length, 7);
  for (const m of SSM_MEASURES) {
    const rows = ssmRows(s, m.key);
    assert.equal(rows.length, 9, m.key);
    const p = s.points.find((x) => x.algorithm === 'DB' && x.mpr === 0.5);
    const r = rows.find((x) => x.algorithm === 'DB' && x.mpr === 0.5);
    assert.equal(r.value, p.ssm[m.key].mean);
    assert.equal(r.lo, p.ssm[m.key].ci95[0]);
    assert.equal(r.hi, p.ssm[m.key].ci95[1]);
    const counts = await marks(ssmSpec(s, m.key));
    assert.equal(counts.line, 3, m.key);
    assert.equal(counts.area, 3, m.key);
  }
});

test('crash measures by car position at one MPR, with intervals', async () => {
  const s = summary2(['SD', 'DB'], [0, 1], { cars: [2, 3, 4, 5] });
  const rows = ssmByCarRows(s, 1, 'injury_risk');
  assert.equal(rows.length, 8);
  const p = s.points.find((x) => x.algorithm === 'SD' && x.mpr === 1);
  assert.equal(rows.find((r) => r.algorithm === 'SD' && r.car === 3).value, p.ssm.by_car[1].injury_risk.mean);
  const counts = await marks(ssmByCarSpec(s, 1, 'delta_v_rear_mps'));
  assert.equal(counts.rect, 8);
  assert.equal(counts.rule, 8);
});

test('points stored before the measures draw nothing and are named', async () => {
  const s = summary2(['SD'], [0, 1], { status: 'not_recorded' });
  assert.equal(hasSsm(s), false);
  assert.equal(unrecordedPoints(s).length, 2);
  assert.equal(ssmSpec(s, 'tet_s').data.values.length, 0);
  assert.equal(ssmByCarRows(s, 0, 'injury_risk').length, 0);
  // summary/1 has no "ssm": nothing either.
  assert.equal(ssmRows(summary(['SD'], [0]), 'tet_s').length, 0);
});

test('the compare view overlays each measure by study and algorithm', async () => {
  const a = summary2(['SD', 'DB'], [0, 1]);
  const b = summary2(['SD'], [0, 1]);
  b.points.forEach((p) => { p.ssm = ssmOf(3); });
  const entries = [{ label: 'base', summary: a }, { label: 'IDM', summary: b }];
  const spec = compareSsmSpec(entries, 'tit_s2');
  assert.deepEqual([...new Set(spec.data.values.map((r) => r.series))].sort(), ['IDM · SD', 'base · DB', 'base · SD']);
  assert.equal(spec.layer[1].encoding.strokeDash.field, 'study');
  assert.equal((await marks(spec)).line, 3);
  const car = compareSsmByCarSpec(entries, 0, 'delta_v_front_mps');
  assert.equal(car.data.values.length, 9);
  assert.equal(car.layer[0].encoding.opacity.field, 'study');
});

test('the table and CSV carry the measures only for summary/2', () => {
  const t1 = summaryTable(summary(['SD'], [0, 1]));
  assert.ok(!t1.header.some((c) => c.startsWith('tet_s')));
  const s = summary2(['SD'], [0, 1]);
  const t2 = summaryTable(s);
  for (const c of ['ssm_status', 'tet_s_mean', 'tit_s2_ci95_lo', 'drac_max_mps2_p95', 'mttc_min_s_median',
    'delta_v_front_mps_mean', 'delta_v_rear_mps_ci95_hi', 'injury_risk_mean', 'drac_conflict_probability', 'car3_injury_risk_mean']) {
    assert.ok(t2.header.includes(c), c);
  }
  assert.equal(t2.rows[1][t2.header.indexOf('tet_s_mean')], s.points[1].ssm.tet_s.mean);
  assert.equal(t2.rows[0][t2.header.indexOf('car3_injury_risk_mean')], s.points[0].ssm.by_car[1].injury_risk.mean);
  // summary/1's columns come first and unchanged.
  assert.deepEqual(t2.header.slice(0, 17), t1.header.slice(0, 17));
});
