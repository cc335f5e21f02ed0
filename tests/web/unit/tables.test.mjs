// web/js/tables.js (and the CSV of web/js/downloads.js): every number of the summary.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { summaryCsv, toCsv } from '../../../web/js/downloads.js';
import { summaryTable } from '../../../web/js/tables.js';
import { summary } from './fixtures.mjs';

test('summaryTable and summaryCsv carry every number, nulls as empty cells', () => {
  const s = summary(['SD'], [0, 1]);
  s.points[1].energy_loss_per_crash_kj = { mean: null, median: null, p95: null };
  const t = summaryTable(s);
  assert.equal(t.rows.length, 2);
  for (const c of ['algorithm', 'mpr', 'crash_rate', 'crash_rate_ci95_lo', 'energy_loss_per_crash_kj_p95', 'min_ttc_s_p5', 'car2_probability', 'car11_ci95_hi']) {
    assert.ok(t.header.includes(c), c);
  }
  assert.equal(t.header.length, 17 + 10 * 4);
  const i = t.header.indexOf('energy_loss_per_crash_kj_mean');
  assert.equal(t.rows[0][i], 20);
  assert.equal(t.rows[1][i], null);
  const csv = summaryCsv(s).split('\r\n');
  assert.equal(csv.length, 4); // header, two rows, final newline
  assert.equal(csv[0].split(',').length, t.header.length);
  assert.equal(csv[2].split(',')[i], '');
  assert.equal(toCsv(['a'], [['x,"y"'], [null]]), 'a\r\n"x,""y"""\r\n\r\n');
});
