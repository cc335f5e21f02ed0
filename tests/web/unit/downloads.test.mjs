// web/js/downloads.js: file names of the downloads.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { slug } from '../../../web/js/downloads.js';

test('slug makes safe file names', () => {
  assert.equal(slug('Crash rate vs MPR (SD/DB)'), 'crash-rate-vs-mpr-sd-db');
  assert.equal(slug('***'), 'chart');
});
