// web/js/specs/replay.js: the replay view's Vega-Lite specs.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { crashMarks, spaceTimeSpec, speedSpec } from '../../../web/js/specs/replay.js';
import { trajectory } from './fixtures.mjs';

test('spaceTimeSpec: every sample once, crashes placed on the striking car', () => {
  const tr = trajectory(11, 20);
  const spec = spaceTimeSpec(tr);
  const [lines, marks] = spec.layer;
  assert.equal(lines.data.values.length, 11 * 20);
  assert.equal(lines.encoding.detail.field, 'car');
  assert.equal(new Set(lines.data.values.map((r) => r.car)).size, 11);
  assert.equal(marks.data.values.length, 1);
  const s = tr.samples.find((x) => x.car === 3 && Math.abs(x.t - 0.5) < 1e-9);
  assert.equal(marks.data.values[0].x, s.x);
  assert.equal(marks.data.values[0].impact_speed, 2.5);
  assert.equal(speedSpec(tr).data.values.length, 220);
  assert.deepEqual(lines.encoding.color.scale.domain, ['leader', 'HV', 'ICV']);
  assert.equal(crashMarks(trajectory(11, 5, [{ car: 2, time_s: 9 }])).length, 0); // outside the trace
});
