// The Vega-Lite specs of web/js/specs/*.js compile with the pinned vega-lite and render
// with vega under node (no browser): the marks each figure is meant to draw exist.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { crashRateSpec, crashByCarSpec, energySpec, histogramSpec, crashLocationSpec } from '../../../web/js/specs/study.js';
import { compareCrashRateSpec } from '../../../web/js/specs/compare.js';
import { spaceTimeSpec, speedSpec } from '../../../web/js/specs/replay.js';
import { paperFigures } from '../../../web/js/specs/paper.js';
import { summary, point, trajectory } from './fixtures.mjs';
import { renderMarks } from './render.mjs';

const marks = renderMarks;

test('crash rate vs MPR: a line and a CI band per algorithm', async () => {
  const { counts, svg } = await marks(crashRateSpec(summary(['SD', 'DB', 'SMC'], [0, 0.5, 1])));
  assert.equal(counts.line, 3);
  assert.equal(counts.area, 3);
  assert.equal(counts.symbol, 9);
  assert.match(svg, /^<svg/);
});

test('crashes by car: one line per MPR, one point per car and MPR', async () => {
  const { counts } = await marks(crashByCarSpec(summary(['SD'], [0, 0.2, 0.5, 1]), 'SD'));
  assert.equal(counts.line, 4);
  assert.equal(counts.symbol, 40);
});

test('energy loss vs MPR: one line per algorithm', async () => {
  const { counts } = await marks(energySpec(summary(['SD', 'DB'], [0, 0.5, 1])));
  assert.equal(counts.line, 2);
});

test('energy histogram: algorithms side by side, one bar per bin kept', async () => {
  const s = { points: [point('SD', 0.5, { hist: [5, 0, 1, 0] }), point('DB', 0.5, { hist: [3, 2, 0, 0] })] };
  const { counts } = await marks(histogramSpec(s, 0.5));
  assert.equal(counts.rect, 6);
});

test('crash location: a bar and an interval per car and algorithm', async () => {
  const { counts } = await marks(crashLocationSpec(summary(['SD', 'DB'], [0.5]), 0.5));
  assert.equal(counts.rect, 20);
  assert.equal(counts.rule, 20);
});

test('space-time and speed: one line per car, crashes as symbols', async () => {
  const tr = trajectory(11, 30, [{ car: 3, time_s: 1.2 }, { car: 7, time_s: 2.0 }]);
  const st = await marks(spaceTimeSpec(tr));
  assert.equal(st.counts.line, 11);
  assert.equal(st.counts.symbol, 2);
  const sp = await marks(speedSpec(tr));
  assert.equal(sp.counts.line, 11);
});

test('compare: one crash-rate line per study and algorithm', async () => {
  const entries = [{ label: 'a', summary: summary(['SD', 'DB'], [0, 1]) }, { label: 'b', summary: summary(['SD', 'DB'], [0, 1]) }];
  const { counts } = await marks(compareCrashRateSpec(entries));
  assert.equal(counts.line, 4);
  assert.equal(counts.area, 4);
});

test('the paper\'s figures (Paper view, report.html): every one renders its marks', async () => {
  const figs = paperFigures(summary(['DB', 'SD', 'SMC', 'TKED'], [0, 0.2, 0.5, 0.8, 1]));
  assert.equal(figs.length, 4 + 2 + 3 + 3);
  for (const f of figs) {
    const { counts } = await marks(f.spec);
    const drawn = (counts.line || 0) + (counts.rect || 0);
    assert.ok(drawn > 0, `${f.name}: ${JSON.stringify(counts)}`);
    if (f.group === 'location') assert.equal(counts.rect, 4 * 10, f.name);
    if (f.group === 'by-car') assert.equal(counts.line, 5, f.name);
  }
});
