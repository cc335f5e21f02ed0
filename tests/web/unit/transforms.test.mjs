import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as T from '../../../web/js/transforms.js';
import { summary, point, trajectory } from './fixtures.mjs';

test('parseRoute names every view and keeps its parameters', () => {
  assert.deepEqual(T.parseRoute(''), { name: 'studies', query: {} });
  assert.equal(T.parseRoute('#/new').name, 'new');
  assert.deepEqual(T.parseRoute('#/studies?status=running').query, { status: 'running' });
  const s = T.parseRoute('#/studies/abc%2F1');
  assert.equal(s.name, 'study');
  assert.equal(s.id, 'abc/1');
  assert.deepEqual(T.parseRoute('#/compare?ids=3,%204,,5').ids, ['3', '4', '5']);
  const r = T.parseRoute('#/replay/9?algorithm=SD&mpr=0.5&iteration=17');
  assert.equal(r.name, 'replay');
  assert.equal(r.id, '9');
  assert.deepEqual(r.query, { algorithm: 'SD', mpr: '0.5', iteration: '17' });
  assert.equal(T.parseRoute('#/nowhere/1/2').name, 'notfound');
});

test('hash builders round-trip through parseRoute', () => {
  assert.equal(T.parseRoute(T.studyHash('a b')).id, 'a b');
  assert.deepEqual(T.parseRoute(T.compareHash(['1', '2'])).ids, ['1', '2']);
  const r = T.parseRoute(T.replayHash('5', { algorithm: 'DB', mpr: 0.30000000000000004, iteration: 0 }));
  assert.deepEqual(r.query, { algorithm: 'DB', mpr: '0.3', iteration: '0' });
});

test('formatMpr shows binary floats as typed', () => {
  assert.equal(T.formatMpr(0.30000000000000004), '0.3');
  assert.equal(T.formatMpr(0), '0');
  assert.equal(T.formatMpr(1), '1');
  assert.equal(T.formatMpr(null), '');
});

test('formatNumber keeps small and null values readable', () => {
  assert.equal(T.formatNumber(null), '—');
  assert.equal(T.formatNumber(12), '12');
  assert.equal(T.formatNumber(0.123456), '0.1235');
  assert.equal(T.formatNumber(0.0000123), '1.23e-5');
});

test('parseMprText accepts a range or a list and names what is wrong', () => {
  assert.deepEqual(T.parseMprText('0:1:0.1'), { from: 0, to: 1, step: 0.1 });
  assert.deepEqual(T.parseMprText(' 0, 0.5 ,1 '), [0, 0.5, 1]);
  assert.deepEqual(T.parseMprText('0 0.2;0.4'), [0, 0.2, 0.4]);
  assert.throws(() => T.parseMprText(''), /range/);
  assert.throws(() => T.parseMprText('0:1'), /from:to:step/);
  assert.throws(() => T.parseMprText('0, x'), /"x" is not a number/);
});

test('buildStudyRequest sends only what differs from the defaults', () => {
  const parameters = [
    { key: 'sd.time_headway_s', kind: 'real', default: 1 },
    { key: 'hv.reaction', kind: 'choice', default: 'onset', choices: ['onset', 'delayed'] },
    { key: 'platoon.n_vehicles', kind: 'integer', default: 11 },
  ];
  const body = T.buildStudyRequest({
    name: '  test ', algorithms: ['SD', 'DB'], mpr: '0:1:0.5', iterations: '200', seed: '',
    params: { 'sd.time_headway_s': '1', 'hv.reaction': 'delayed', 'platoon.n_vehicles': '', 'x.unknown': 'abc' },
  }, parameters);
  assert.deepEqual(body, {
    name: 'test', algorithms: ['SD', 'DB'], mpr: { from: 0, to: 1, step: 0.5 }, iterations: 200,
    params: { 'hv.reaction': 'delayed', 'x.unknown': 'abc' },
  });
  const withSeed = T.buildStudyRequest({ algorithms: ['SD'], mpr: '0', iterations: '1', seed: '42', params: { 'sd.time_headway_s': '1.5' } }, parameters);
  assert.equal(withSeed.seed, 42);
  assert.deepEqual(withSeed.params, { 'sd.time_headway_s': 1.5 });
  assert.equal(withSeed.name, undefined);
  assert.ok(Number.isNaN(T.buildStudyRequest({ algorithms: [], mpr: '0', iterations: '' }).iterations));
});

test('fieldTarget maps the server\'s error fields to form controls', () => {
  const keys = ['sd.time_headway_s', 'hv.reaction_time_s.mean'];
  assert.deepEqual(T.fieldTarget('iterations', keys), { kind: 'field', key: 'iterations' });
  assert.deepEqual(T.fieldTarget('mpr.step', keys), { kind: 'field', key: 'mpr' });
  assert.deepEqual(T.fieldTarget('algorithms[1]', keys), { kind: 'field', key: 'algorithms' });
  assert.deepEqual(T.fieldTarget('params.sd.time_headway_s', keys), { kind: 'param', key: 'sd.time_headway_s' });
  assert.deepEqual(T.fieldTarget('sd.time_headway_s', keys), { kind: 'param', key: 'sd.time_headway_s' });
  assert.deepEqual(T.fieldTarget('/params/hv.reaction_time_s.mean', keys), { kind: 'param', key: 'hv.reaction_time_s.mean' });
  assert.equal(T.fieldTarget('body', keys), null);
  assert.equal(T.fieldTarget('params.nope', keys), null);
  assert.equal(T.fieldTarget('', keys), null);
});

test('groupParameters groups by the first part of the key, in order', () => {
  const g = T.groupParameters([{ key: 'hv.a' }, { key: 'sd.b' }, { key: 'hv.c' }]);
  assert.deepEqual(g.map((x) => [x.group, x.params.map((p) => p.key)]), [['hv', ['hv.a', 'hv.c']], ['sd', ['sd.b']]]);
  assert.equal(T.parameterHint({ unit: 's', default: 1, min: 0, max: 10 }), 'unit s · default 1 · range [0, 10]');
  assert.match(T.parameterHint({ kind: 'choice', default: 'time', choices: ['time', 'distance'] }), /one of time, distance/);
  assert.equal(T.parameterHint({ unit: 's', default: 0.1, min: 0, max: 1, min_exclusive: true }), 'unit s · default 0.1 · range (0, 1]');
  assert.equal(T.parameterHint({ unit: '-', default: 11, min: 2, max: 64, range: '[2, 64], a whole number' }), 'default 11 · range [2, 64], a whole number');
});

test('progress comes from the study, clamped, and is 100 once successful', () => {
  assert.equal(T.progressOf({ status: 'running', progress: 42 }), 42);
  assert.equal(T.progressOf({ status: 'running', iterations_done: 30, iterations_total: 120 }), 25);
  assert.equal(T.progressOf({ status: 'running', progress: 140 }), 100);
  assert.equal(T.progressOf({ status: 'successful', progress: 99 }), 100);
  assert.equal(T.progressLabel({ status: 'running', progress: 50.7, iterations_done: 5, iterations_total: 10 }), '50 % (5 / 10 iterations)');
  assert.equal(T.isActive({ status: 'accepted' }), true);
  assert.equal(T.isActive({ status: 'dismissed' }), false);
  const row = T.studyRow({ id: 3, status: 'running', progress: 10, algorithms: ['SD'], mpr: [0, 0.30000000000000004] });
  assert.equal(row.name, 'study 3');
  assert.equal(row.mpr, '0, 0.3');
  assert.equal(row.cancellable, true);
});

test('defaultMprChoices picks the study MPRs nearest 0.2, 0.5, 0.8 without repeats', () => {
  assert.deepEqual(T.defaultMprChoices([0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1]), [0.2, 0.5, 0.8]);
  assert.deepEqual(T.defaultMprChoices([0, 0.5, 1]), [0, 0.5, 1]);
  assert.deepEqual(T.defaultMprChoices([0.5]), [0.5]);
  assert.deepEqual(T.defaultMprChoices([]), []);
});

test('crashByCarSpec has one row per car and MPR of the chosen algorithm', () => {
  const s = summary(['SD', 'DB'], [0, 0.5, 1]);
  const rows = T.crashByCarRows(s, 'SD');
  assert.equal(rows.length, 30);
  assert.deepEqual([...new Set(rows.map((r) => r.mpr))], ['0', '0.5', '1']);
  assert.equal(rows[0].car, 2);
  assert.equal(rows[0].probability, 10 / 100);
  const spec = T.crashByCarSpec(s, 'DB');
  assert.equal(spec.data.values.length, 30);
  assert.deepEqual(spec.encoding.color.sort, ['0', '0.5', '1']);
  assert.match(spec.title, /^DB/);
});

test('metricRows and crashRateSpec: one series per algorithm, CI as the band, nulls dropped', () => {
  const s = summary(['SD', 'DB'], [0, 0.5]);
  s.points[1].crash_rate = null;
  s.points[1].crash_rate_ci95 = null;
  const rows = T.metricRows(s, 'crash_rate');
  assert.equal(rows.length, 4);
  assert.deepEqual(rows.map((r) => `${r.series}@${r.mpr}`), ['DB@0', 'DB@0.5', 'SD@0', 'SD@0.5']);
  const spec = T.crashRateSpec(s);
  assert.equal(spec.data.values.length, 3);
  const [band, line] = spec.layer;
  assert.equal(band.mark.type, 'area');
  assert.equal(band.encoding.y.field, 'lo');
  assert.equal(band.encoding.y2.field, 'hi');
  assert.equal(line.encoding.y.field, 'value');
  const sd0 = spec.data.values.find((r) => r.series === 'SD' && r.mpr === 0);
  assert.deepEqual([sd0.lo, sd0.hi], s.points[0].crash_rate_ci95);
});

test('energySpec plots the mean energy loss per iteration', () => {
  const s = summary(['SD'], [0, 1]);
  const spec = T.energySpec(s);
  assert.deepEqual(spec.data.values.map((r) => r.value), s.points.map((p) => p.mean_energy_loss_per_iteration_kj));
  assert.deepEqual(T.metricRows(summary(['SD'], [0], {}), 'energy_per_crash').map((r) => r.value), [20]);
});

test('histogramRows: one bar per bin and algorithm, trailing empty bins left out', () => {
  const s = { points: [point('SD', 0.5, { hist: [5, 0, 1, 0] }), point('DB', 0.5, { hist: [3, 2, 0, 0] }), point('SD', 0, { hist: [1, 1, 1, 1] })] };
  const rows = T.histogramRows(s, 0.5000000000000001);
  assert.equal(rows.length, 6); // bins 0..2 for two algorithms; bin 3 is empty everywhere
  assert.deepEqual(rows.filter((r) => r.algorithm === 'SD').map((r) => r.count), [5, 0, 1]);
  assert.equal(rows[0].label, '0–20');
  assert.equal(rows.find((r) => r.algorithm === 'SD' && r.bin === 0).share, 5 / 6);
  const spec = T.histogramSpec(s, 0.5);
  assert.equal(spec.encoding.xOffset.field, 'algorithm');
  assert.deepEqual(spec.encoding.x.sort, ['0–20', '20–40', '40–60']);
  assert.equal(T.histogramRows({ points: [point('SD', 1, { hist: [0, 0, 0, 0] })] }, 1).length, 1);
});

test('crashLocationRows: every car of every algorithm at the chosen MPR', () => {
  const s = summary(['SD', 'DB', 'SMC'], [0.2, 0.8]);
  const rows = T.crashLocationRows(s, 0.8);
  assert.equal(rows.length, 30);
  assert.deepEqual([...new Set(rows.map((r) => r.series))], ['SD', 'DB', 'SMC']);
  const spec = T.crashLocationSpec(s, 0.8);
  assert.equal(spec.layer[0].mark.type, 'bar');
  assert.equal(spec.layer[1].mark.type, 'rule');
  assert.match(spec.title, /MPR 0\.8/);
});

test('summaryTable and summaryCsv carry every number, nulls as empty cells', () => {
  const s = summary(['SD'], [0, 1]);
  s.points[1].energy_loss_per_crash_kj = { mean: null, median: null, p95: null };
  const t = T.summaryTable(s);
  assert.equal(t.rows.length, 2);
  for (const c of ['algorithm', 'mpr', 'crash_rate', 'crash_rate_ci95_lo', 'energy_loss_per_crash_kj_p95', 'min_ttc_s_p5', 'car2_probability', 'car11_ci95_hi']) {
    assert.ok(t.header.includes(c), c);
  }
  assert.equal(t.header.length, 17 + 10 * 4);
  const i = t.header.indexOf('energy_loss_per_crash_kj_mean');
  assert.equal(t.rows[0][i], 20);
  assert.equal(t.rows[1][i], null);
  const csv = T.summaryCsv(s).split('\r\n');
  assert.equal(csv.length, 4); // header, two rows, final newline
  assert.equal(csv[0].split(',').length, t.header.length);
  assert.equal(csv[2].split(',')[i], '');
  assert.equal(T.toCsv(['a'], [['x,"y"'], [null]]), 'a\r\n"x,""y"""\r\n\r\n');
});

test('flattenConfig and configDifferences find the changed parameter', () => {
  assert.deepEqual(T.flattenConfig({ b: { y: 2, x: 1 }, a: 'z' }), [['a', 'z'], ['b.x', 1], ['b.y', 2]]);
  assert.deepEqual(T.flattenConfig({ 'sd.t': 1, 'crash.r': 0 }), [['crash.r', 0], ['sd.t', 1]]);
  const a = { id: 1, seed: 7, config: { 'sd.time_headway_s': 1, 'crash.restitution': 0 } };
  const b = { id: 2, seed: 7, config: { 'sd.time_headway_s': 1.5, 'crash.restitution': 0 } };
  assert.deepEqual(T.configDifferences([a, b]), [{ key: 'sd.time_headway_s', values: ['1', '1.5'] }]);
  assert.deepEqual(T.configDifferences([a, { ...a, id: 3 }]), []);
  assert.deepEqual(T.studyLabels([{ id: 1, name: 'x' }, { id: 2, name: 'x' }, { id: 3 }]), ['x (#1)', 'x (#2)', 'study 3']);
});

test('compare specs name each line by study and algorithm', () => {
  const entries = [{ label: 'base', summary: summary(['SD', 'DB'], [0, 1]) }, { label: 'T=1.5', summary: summary(['SD'], [0, 1]) }];
  const spec = T.compareCrashRateSpec(entries);
  assert.deepEqual([...new Set(spec.data.values.map((r) => r.series))].sort(), ['T=1.5 · SD', 'base · DB', 'base · SD']);
  assert.equal(spec.layer[1].encoding.color.field, 'algorithm');
  assert.equal(spec.layer[1].encoding.strokeDash.field, 'study');
  assert.equal(spec.layer[0].encoding.detail.field, 'series');
  assert.equal(T.crashRateSpec(entries[0].summary).layer[1].encoding.strokeDash, undefined);
  assert.equal(T.compareEnergySpec(entries).data.values.length, 6);
  assert.equal(T.compareLocationSpec(entries, 1).layer[0].encoding.opacity.field, 'study');
  assert.equal(T.compareLocationSpec(entries, 1).data.values.length, 30);
});

test('spaceTimeSpec: every sample once, crashes placed on the striking car', () => {
  const tr = trajectory(11, 20);
  const spec = T.spaceTimeSpec(tr);
  const [lines, marks] = spec.layer;
  assert.equal(lines.data.values.length, 11 * 20);
  assert.equal(lines.encoding.detail.field, 'car');
  assert.equal(new Set(lines.data.values.map((r) => r.car)).size, 11);
  assert.equal(marks.data.values.length, 1);
  const s = tr.samples.find((x) => x.car === 3 && Math.abs(x.t - 0.5) < 1e-9);
  assert.equal(marks.data.values[0].x, s.x);
  assert.equal(marks.data.values[0].impact_speed, 2.5);
  assert.equal(T.speedSpec(tr).data.values.length, 220);
  assert.deepEqual(lines.encoding.color.scale.domain, ['leader', 'HV', 'ICV']);
  assert.equal(T.crashMarks(trajectory(11, 5, [{ car: 2, time_s: 9 }])).length, 0); // outside the trace
});

test('slug makes safe file names', () => {
  assert.equal(T.slug('Crash rate vs MPR (SD/DB)'), 'crash-rate-vs-mpr-sd-db');
  assert.equal(T.slug('***'), 'chart');
});
