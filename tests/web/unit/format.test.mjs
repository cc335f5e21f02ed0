// web/js/format.js: numbers and MPR values as text.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { formatMpr, formatNumber } from '../../../web/js/format.js';

test('formatMpr shows binary floats as typed', () => {
  assert.equal(formatMpr(0.30000000000000004), '0.3');
  assert.equal(formatMpr(0), '0');
  assert.equal(formatMpr(1), '1');
  assert.equal(formatMpr(null), '');
});

test('formatNumber keeps small and null values readable', () => {
  assert.equal(formatNumber(null), '—');
  assert.equal(formatNumber(12), '12');
  assert.equal(formatNumber(0.123456), '0.1235');
  assert.equal(formatNumber(0.0000123), '1.23e-5');
});
