// web/js/study_form.js: the new-study form's values, request body and error fields.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { buildStudyRequest, fieldTarget, groupParameters, parameterHint, parseMprText } from '../../../web/js/study_form.js';

test('parseMprText accepts a range or a list and names what is wrong', () => {
  assert.deepEqual(parseMprText('0:1:0.1'), { from: 0, to: 1, step: 0.1 });
  assert.deepEqual(parseMprText(' 0, 0.5 ,1 '), [0, 0.5, 1]);
  assert.deepEqual(parseMprText('0 0.2;0.4'), [0, 0.2, 0.4]);
  assert.throws(() => parseMprText(''), /range/);
  assert.throws(() => parseMprText('0:1'), /from:to:step/);
  assert.throws(() => parseMprText('0, x'), /"x" is not a number/);
});

test('buildStudyRequest sends only what differs from the defaults', () => {
  const parameters = [
    { key: 'sd.time_headway_s', kind: 'real', default: 1 },
    { key: 'hv.reaction', kind: 'choice', default: 'onset', choices: ['onset', 'delayed'] },
    { key: 'platoon.n_vehicles', kind: 'integer', default: 11 },
  ];
  const body = buildStudyRequest({
    name: '  test ', algorithms: ['SD', 'DB'], mpr: '0:1:0.5', iterations: '200', seed: '',
    params: { 'sd.time_headway_s': '1', 'hv.reaction': 'delayed', 'platoon.n_vehicles': '', 'x.unknown': 'abc' },
  }, parameters);
  assert.deepEqual(body, {
    name: 'test', algorithms: ['SD', 'DB'], mpr: { from: 0, to: 1, step: 0.5 }, iterations: 200,
    params: { 'hv.reaction': 'delayed', 'x.unknown': 'abc' },
  });
  const withSeed = buildStudyRequest({ algorithms: ['SD'], mpr: '0', iterations: '1', seed: '42', params: { 'sd.time_headway_s': '1.5' } }, parameters);
  assert.equal(withSeed.seed, 42);
  assert.deepEqual(withSeed.params, { 'sd.time_headway_s': 1.5 });
  assert.equal(withSeed.name, undefined);
  assert.ok(Number.isNaN(buildStudyRequest({ algorithms: [], mpr: '0', iterations: '' }).iterations));
});

test('fieldTarget maps the server\'s error fields to form controls', () => {
  const keys = ['sd.time_headway_s', 'hv.reaction_time_s.mean'];
  assert.deepEqual(fieldTarget('iterations', keys), { kind: 'field', key: 'iterations' });
  assert.deepEqual(fieldTarget('mpr.step', keys), { kind: 'field', key: 'mpr' });
  assert.deepEqual(fieldTarget('algorithms[1]', keys), { kind: 'field', key: 'algorithms' });
  assert.deepEqual(fieldTarget('params.sd.time_headway_s', keys), { kind: 'param', key: 'sd.time_headway_s' });
  assert.deepEqual(fieldTarget('sd.time_headway_s', keys), { kind: 'param', key: 'sd.time_headway_s' });
  assert.deepEqual(fieldTarget('/params/hv.reaction_time_s.mean', keys), { kind: 'param', key: 'hv.reaction_time_s.mean' });
  assert.equal(fieldTarget('body', keys), null);
  assert.equal(fieldTarget('params.nope', keys), null);
  assert.equal(fieldTarget('', keys), null);
});

test('groupParameters groups by the first part of the key, in order', () => {
  const g = groupParameters([{ key: 'hv.a' }, { key: 'sd.b' }, { key: 'hv.c' }]);
  assert.deepEqual(g.map((x) => [x.group, x.params.map((p) => p.key)]), [['hv', ['hv.a', 'hv.c']], ['sd', ['sd.b']]]);
  assert.equal(parameterHint({ unit: 's', default: 1, min: 0, max: 10 }), 'unit s · default 1 · range [0, 10]');
  assert.match(parameterHint({ kind: 'choice', default: 'time', choices: ['time', 'distance'] }), /one of time, distance/);
  assert.equal(parameterHint({ unit: 's', default: 0.1, min: 0, max: 1, min_exclusive: true }), 'unit s · default 0.1 · range (0, 1]');
  assert.equal(parameterHint({ unit: '-', default: 11, min: 2, max: 64, range: '[2, 64], a whole number' }), 'default 11 · range [2, 64], a whole number');
});
