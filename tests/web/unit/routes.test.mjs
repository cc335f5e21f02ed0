// web/js/routes.js: hash routes parsed and built.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { compareHash, parseRoute, replayHash, studyHash } from '../../../web/js/routes.js';

test('parseRoute names every view and keeps its parameters', () => {
  assert.deepEqual(parseRoute(''), { name: 'studies', query: {} });
  assert.equal(parseRoute('#/new').name, 'new');
  assert.deepEqual(parseRoute('#/studies?status=running').query, { status: 'running' });
  const s = parseRoute('#/studies/abc%2F1');
  assert.equal(s.name, 'study');
  assert.equal(s.id, 'abc/1');
  assert.deepEqual(parseRoute('#/compare?ids=3,%204,,5').ids, ['3', '4', '5']);
  const r = parseRoute('#/replay/9?algorithm=SD&mpr=0.5&iteration=17');
  assert.equal(r.name, 'replay');
  assert.equal(r.id, '9');
  assert.deepEqual(r.query, { algorithm: 'SD', mpr: '0.5', iteration: '17' });
  assert.equal(parseRoute('#/nowhere/1/2').name, 'notfound');
});

test('hash builders round-trip through parseRoute', () => {
  assert.equal(parseRoute(studyHash('a b')).id, 'a b');
  assert.deepEqual(parseRoute(compareHash(['1', '2'])).ids, ['1', '2']);
  const r = parseRoute(replayHash('5', { algorithm: 'DB', mpr: 0.30000000000000004, iteration: 0 }));
  assert.deepEqual(r.query, { algorithm: 'DB', mpr: '0.3', iteration: '0' });
});

test('the compare route keeps two sweep points of one study', () => {
  const q = new URLSearchParams({ ids: '3', a: 'SD@0.5@hv.reaction_time_s.mean=1.2', b: 'DB@0.5@hv.reaction_time_s.mean=0.8' });
  const r = parseRoute(`#/compare?${q}`);
  assert.deepEqual(r.ids, ['3']);
  assert.equal(r.query.a, 'SD@0.5@hv.reaction_time_s.mean=1.2');
  assert.equal(r.query.b, 'DB@0.5@hv.reaction_time_s.mean=0.8');
});
