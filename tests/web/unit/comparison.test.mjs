// web/js/comparison.js (with web/js/tables.js's flattenConfig): studies side by side.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { configDifferences, studyLabels } from '../../../web/js/comparison.js';
import { flattenConfig } from '../../../web/js/tables.js';

test('flattenConfig and configDifferences find the changed parameter', () => {
  assert.deepEqual(flattenConfig({ b: { y: 2, x: 1 }, a: 'z' }), [['a', 'z'], ['b.x', 1], ['b.y', 2]]);
  assert.deepEqual(flattenConfig({ 'sd.t': 1, 'crash.r': 0 }), [['crash.r', 0], ['sd.t', 1]]);
  const a = { id: 1, seed: 7, config: { 'sd.time_headway_s': 1, 'crash.restitution': 0 } };
  const b = { id: 2, seed: 7, config: { 'sd.time_headway_s': 1.5, 'crash.restitution': 0 } };
  assert.deepEqual(configDifferences([a, b]), [{ key: 'sd.time_headway_s', values: ['1', '1.5'] }]);
  assert.deepEqual(configDifferences([a, { ...a, id: 3 }]), []);
  assert.deepEqual(studyLabels([{ id: 1, name: 'x' }, { id: 2, name: 'x' }, { id: 3 }]), ['x (#1)', 'x (#2)', 'study 3']);
});
