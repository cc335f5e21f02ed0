// The Paper view's data shaping: the claims table from a platoonlab.claims/1
// document (web/js/claims.js), the list of the paper's figures from a summary
// (web/js/specs/paper.js), the "Reproduce the paper" preset and the route.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { claimsTable, evidenceNumbers, verdictSummary } from '../../../web/js/claims.js';
import { paperFigures, paperMprs } from '../../../web/js/specs/paper.js';
import { PAPER_PRESET, buildStudyRequest, orderAlgorithms, paperPreset } from '../../../web/js/study_form.js';
import { paperHash, parseRoute } from '../../../web/js/routes.js';
import { summary } from './fixtures.mjs';

// Shaped like the evaluator's output (server/study/claims.cc): a compared claim with
// parts and both readings, a not-covered one, the level claim.
const doc = {
  schema: 'platoonlab.claims/1',
  claims: [
    {
      id: '1', text: 'DB: crash rate and energy loss rise from MPR 0 to 0.1.', source: 'III.A', paper: 'both increase',
      metric: 'crash rate', verdict: 'partial',
      evidence: {
        summary: 'crash rate rises: 0 of 1 on the claimed side',
        parts: [{ part: 'crash rate rises', comparisons: [{ what: 'DB@0.1 - DB@0', metric: 'crash_rate', claimed: '> 0', estimate: 0.003, ci95: [-0.01, 0.02], ci95_holm: [-0.004, 0.01] }] }],
        numbers: [{ point: 'DB@0', metric: 'crash_rate', value: 0.1, ci95: [0.09, 0.11] }],
      },
      readings: { crash_rate: { verdict: 'partial', summary: 'a' }, any_crash_probability: { verdict: 'pass', evidence: { summary: 'b' } } },
    },
    { id: '5', text: 'TKED has no crash at MPR 1.', source: 'III.B', metric: 'crashes', verdict: 'not_covered', evidence: { summary: 'needs points TKED at MPR 1' } },
    { id: '14', text: 'The level.', source: 'III.A', metric: 'crash rate', verdict: 'info', evidence: { summary: 'SD: 0.11 at MPR 0' } },
    { id: '99', text: 'from a newer server', verdict: 'unheard-of', evidence: {} },
  ],
  provenance: { seed: 1 },
};

test('claimsTable: one row per claim, verdicts under both readings, evidence as lines', () => {
  const t = claimsTable(doc);
  assert.deepEqual(t.rows.map((r) => r.id), ['1', '5', '14', '99']);
  assert.deepEqual(t.rows.map((r) => r.verdict), ['partial', 'not_covered', 'info', 'not_covered']);
  assert.equal(t.rows[1].label, 'not covered');
  assert.deepEqual(t.rows[0].readings.map((r) => [r.key, r.verdict, r.summary]),
    [['crash_rate', 'partial', 'a'], ['any_crash_probability', 'pass', 'b']]);
  assert.deepEqual(t.rows[1].readings, []);
  assert.equal(t.rows[0].summary, 'crash rate rises: 0 of 1 on the claimed side');
  assert.deepEqual(t.rows[0].numbers, [
    'DB@0.1 - DB@0 crash_rate: +0.003 [-0.004, 0.01], claimed > 0',
    'DB@0 crash_rate: 0.1 [0.09, 0.11]',
  ]);
  assert.deepEqual(t.counts, { pass: 0, fail: 0, partial: 1, not_covered: 2, info: 1 });
  assert.equal(verdictSummary(t.counts), '1 partial, 2 not covered, 1 info');
  assert.deepEqual(claimsTable(null), { rows: [], counts: { pass: 0, fail: 0, partial: 0, not_covered: 0, info: 0 } });
});

test('evidenceNumbers keeps at most `limit` lines and says how many more', () => {
  const numbers = Array.from({ length: 11 }, (_, i) => ({ point: `SD@${i / 10}`, metric: 'crash_rate', value: i, ci95: [i, i] }));
  const lines = evidenceNumbers({ numbers }, 4);
  assert.equal(lines.length, 5);
  assert.equal(lines[4], '… 7 more in the JSON');
});

test('paperFigures: by car per algorithm, the two trends, histograms and locations at 0.2/0.5/0.8', () => {
  const s = summary(['DB', 'SD'], [0, 0.2, 0.5, 0.8, 1]);
  const figs = paperFigures(s);
  assert.deepEqual(figs.map((f) => f.name), [
    'paper-by-car-DB', 'paper-by-car-SD', 'paper-crash-rate', 'paper-energy',
    'paper-histogram-0.2', 'paper-histogram-0.5', 'paper-histogram-0.8',
    'paper-location-0.2', 'paper-location-0.5', 'paper-location-0.8',
  ]);
  assert.deepEqual([...new Set(figs.map((f) => f.group))], ['by-car', 'trends', 'histograms', 'location']);
  const hist = figs.find((f) => f.name === 'paper-histogram-0.5');
  assert.deepEqual([...new Set(hist.spec.data.values.map((r) => r.algorithm))], ['DB', 'SD']);
  const loc = figs.find((f) => f.name === 'paper-location-0.8');
  assert.equal(loc.spec.layer[0].data, undefined);
  assert.equal(loc.spec.data.values.length, 2 * 10); // two algorithms, cars 2..11
  assert.match(loc.spec.title, /MPR 0\.8/);
  for (const f of figs) assert.ok(f.spec.data.values.length > 0, f.name);
  // Pure: the same summary gives the same specs.
  assert.equal(JSON.stringify(paperFigures(s)), JSON.stringify(figs));
  assert.deepEqual(paperFigures({ points: [] }), []);
});

test('paperMprs: the paper\'s MPRs the study has, else the nearest ones', () => {
  assert.deepEqual(paperMprs(summary(['SD'], [0, 0.2, 0.30000000000000004, 0.5, 0.8])), [0.2, 0.5, 0.8]);
  assert.deepEqual(paperMprs(summary(['SD'], [0, 0.5, 1])), [0.5]);
  assert.deepEqual(paperMprs(summary(['SD'], [0, 1])), [0, 1]);
});

// The catalogue as GET /api/v1/algorithms lists it (names and the paper flag).
const CATALOGUE = ['DB', 'SD', 'SMC', 'TKED', 'ACC', 'CACC_PATH', 'CACC_PLOEG', 'MS_ACC', 'MS_CACC']
  .map((name, i) => ({ name, paper: i < 4 }));

test('the "Reproduce the paper" preset is the paper\'s design, its algorithms the catalogue\'s paper rows', () => {
  const body = buildStudyRequest({ ...paperPreset(CATALOGUE), seed: '', params: {} });
  assert.deepEqual(body, {
    name: 'Reproduce the paper', algorithms: ['DB', 'SD', 'SMC', 'TKED'], mpr: { from: 0, to: 1, step: 0.1 }, iterations: 1000,
  });
  assert.throws(() => { PAPER_PRESET.name = 'X'; });
});

test('the form lists the paper\'s algorithms first, then the baselines, from the catalogue', () => {
  const shuffled = [CATALOGUE[5], CATALOGUE[0], CATALOGUE[8], CATALOGUE[2], CATALOGUE[1], CATALOGUE[4], CATALOGUE[3], CATALOGUE[6], CATALOGUE[7]];
  assert.deepEqual(orderAlgorithms(shuffled).map((a) => a.name),
    ['DB', 'SMC', 'SD', 'TKED', 'CACC_PATH', 'MS_CACC', 'ACC', 'CACC_PLOEG', 'MS_ACC']);
  assert.deepEqual(orderAlgorithms(CATALOGUE).map((a) => a.name), CATALOGUE.map((a) => a.name));
});

test('the Paper view\'s route', () => {
  assert.deepEqual(parseRoute('#/studies/7/paper'), { name: 'paper', id: '7', query: {} });
  assert.deepEqual(parseRoute(paperHash('a/b')), { name: 'paper', id: 'a/b', query: {} });
  assert.equal(parseRoute('#/studies/7/other').name, 'notfound');
});
