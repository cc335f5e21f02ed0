// web/js/summary.js: reading the summary document.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { defaultMprChoices } from '../../../web/js/summary.js';

test('defaultMprChoices picks the study MPRs nearest 0.2, 0.5, 0.8 without repeats', () => {
  assert.deepEqual(defaultMprChoices([0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1]), [0.2, 0.5, 0.8]);
  assert.deepEqual(defaultMprChoices([0, 0.5, 1]), [0, 0.5, 1]);
  assert.deepEqual(defaultMprChoices([0.5]), [0.5]);
  assert.deepEqual(defaultMprChoices([]), []);
});
