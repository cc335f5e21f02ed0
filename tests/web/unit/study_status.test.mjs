// web/js/study_status.js: a study's status, progress and table row.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { isActive, progressLabel, progressOf, studyRow } from '../../../web/js/study_status.js';

test('progress comes from the study, clamped, and is 100 once successful', () => {
  assert.equal(progressOf({ status: 'running', progress: 42 }), 42);
  assert.equal(progressOf({ status: 'running', iterations_done: 30, iterations_total: 120 }), 25);
  assert.equal(progressOf({ status: 'running', progress: 140 }), 100);
  assert.equal(progressOf({ status: 'successful', progress: 99 }), 100);
  assert.equal(progressLabel({ status: 'running', progress: 50.7, iterations_done: 5, iterations_total: 10 }), '50 % (5 / 10 iterations)');
  assert.equal(isActive({ status: 'accepted' }), true);
  assert.equal(isActive({ status: 'dismissed' }), false);
  const row = studyRow({ id: 3, status: 'running', progress: 10, algorithms: ['SD'], mpr: [0, 0.30000000000000004] });
  assert.equal(row.name, 'study 3');
  assert.equal(row.mpr, '0, 0.3');
  assert.equal(row.cancellable, true);
});
