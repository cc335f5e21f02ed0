// web/js/specs/compare.js: the compare view's Vega-Lite specs.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { compareCrashRateSpec, compareEnergySpec, compareLocationSpec } from '../../../web/js/specs/compare.js';
import { crashRateSpec } from '../../../web/js/specs/study.js';
import { summary } from './fixtures.mjs';

test('compare specs name each line by study and algorithm', () => {
  const entries = [{ label: 'base', summary: summary(['SD', 'DB'], [0, 1]) }, { label: 'T=1.5', summary: summary(['SD'], [0, 1]) }];
  const spec = compareCrashRateSpec(entries);
  assert.deepEqual([...new Set(spec.data.values.map((r) => r.series))].sort(), ['T=1.5 · SD', 'base · DB', 'base · SD']);
  assert.equal(spec.layer[1].encoding.color.field, 'algorithm');
  assert.equal(spec.layer[1].encoding.strokeDash.field, 'study');
  assert.equal(spec.layer[0].encoding.detail.field, 'series');
  assert.equal(crashRateSpec(entries[0].summary).layer[1].encoding.strokeDash, undefined);
  assert.equal(compareEnergySpec(entries).data.values.length, 6);
  assert.equal(compareLocationSpec(entries, 1).layer[0].encoding.opacity.field, 'study');
  assert.equal(compareLocationSpec(entries, 1).data.values.length, 30);
});
