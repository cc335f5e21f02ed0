// `platoonlab reproduce` end to end on a small run: the three files, the
// claims document's schema, and report.html opened from disk in Debian's
// Chromium (through playwright-core) with every request refused, so that it must
// draw every figure from what it inlines, without a console error.
// Usage: node tests/web/report.test.mjs <platoonlab binary> <web dir>
// Prints one line per check and closes with "N passed, M failed"; exit 1 on failure.

import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

import { launchChromium, makeChecks } from './harness.mjs';

const [binary, webDirArg] = process.argv.slice(2);
if (!binary || !webDirArg) {
  console.error('usage: node report.test.mjs <platoonlab binary> <web dir>');
  process.exit(2);
}
const webDir = path.resolve(webDirArg);

const { check, finish } = makeChecks();

const VERDICTS = new Set(['pass', 'fail', 'partial', 'not_covered', 'info']);
// The figures the issue lists: crashes by car for each of the 4 algorithms,
// crash rate, energy, 3 histograms, 3 crash-location charts.
const FIGURES = 4 + 1 + 1 + 3 + 3;

const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'platoonlab-reproduce-'));
let browser = null;
try {
  const run = spawnSync(binary, ['reproduce', '--iterations', '100', '--tked-iterations', '8', '--seed', '7',
    '--threads', '2', '--out', dir], { encoding: 'utf8', timeout: 90000 });
  check('reproduce exits 0', run.status === 0, `${run.status} ${run.stderr}`);
  check('reproduce prints the claims table', /\| # \| claim \| the paper \|/.test(run.stdout));
  for (const f of ['claims.json', 'report.md', 'report.html']) {
    check(`writes ${f}`, fs.existsSync(path.join(dir, f)) && fs.statSync(path.join(dir, f)).size > 0);
  }

  const claims = JSON.parse(fs.readFileSync(path.join(dir, 'claims.json'), 'utf8'));
  check('claims.json has schema platoonlab.claims/1', claims.schema === 'platoonlab.claims/1');
  check('claims.json has the 14 claims, ids 1..14',
    Array.isArray(claims.claims) && claims.claims.map((c) => c.id).join(',') === '1,2,3,4,5,6,7,8,9,10,11,12,13,14');
  const bad = claims.claims.filter((c) => !(typeof c.text === 'string' && typeof c.source === 'string'
    && typeof c.metric === 'string' && VERDICTS.has(c.verdict) && c.evidence && typeof c.evidence === 'object'));
  check('every claim has text, source, metric, a verdict and evidence', bad.length === 0, JSON.stringify(bad[0] || {}).slice(0, 200));
  const byReading = claims.claims.filter((c) => c.readings);
  check('reading-dependent claims carry both readings', byReading.length >= 5
    && byReading.every((c) => VERDICTS.has(c.readings.crash_rate.verdict) && VERDICTS.has(c.readings.any_crash_probability.verdict)));
  check('claim 14 (the level) is info', claims.claims[13].verdict === 'info');
  const withCis = claims.claims.filter((c) => (c.evidence.parts || []).some((p) => p.comparisons.some((x) => Array.isArray(x.ci95_holm))));
  check('comparisons carry Holm-adjusted 95 % CIs', withCis.length >= 10);
  const prov = claims.provenance || {};
  check('provenance: version, seed, iterations, every resolved parameter',
    typeof prov.version === 'string' && prov.seed === 7 && prov.iterations === 100 && prov.tked_iterations === 8
    && prov.config && prov.config['hv.brake_lights'] && prov.config['tked.hv_prediction']
    && 'hv.looming_threshold_radps' in prov.config && Object.keys(prov.config).length > 40);

  const md = fs.readFileSync(path.join(dir, 'report.md'), 'utf8');
  check('report.md has the claims table and the figures\' data',
    md.includes('| # | claim |') && md.includes("## Figures' data") && md.includes('crashes by car per MPR'));

  browser = await launchChromium(webDir);
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
  const requested = [];
  await context.route('**/*', (route) => {
    const u = route.request().url();
    if (u.startsWith('file:')) return route.continue();
    requested.push(u);
    return route.abort();
  });
  const page = await context.newPage();
  const errors = [];
  page.on('console', (msg) => { if (msg.type() === 'error') errors.push(msg.text()); });
  page.on('pageerror', (err) => errors.push(`pageerror: ${err.message}`));
  await page.goto(pathToFileURL(path.join(dir, 'report.html')).href);
  await page.waitForFunction(() => document.body.hasAttribute('data-figures'), null, { timeout: 30000 });
  const drawn = await page.getAttribute('body', 'data-figures');
  check(`report.html draws all ${FIGURES} figures`, drawn === String(FIGURES), drawn);
  const figures = await page.$$eval('#figures .figure', (fs) => fs.map((f) => {
    const svg = f.querySelector('svg');
    return svg ? svg.querySelectorAll('path, rect, line, symbol').length : 0;
  }));
  check('every figure is an SVG with marks', figures.length === FIGURES && figures.every((n) => n > 10), JSON.stringify(figures));
  const rows = await page.$$eval('table tr', (r) => r.length);
  check('report.html shows the claims table', rows === 15, String(rows));
  check('report.html requested nothing outside the file', requested.length === 0, requested.slice(0, 3).join(' '));
  check('report.html logged no console errors', errors.length === 0, errors.slice(0, 3).join(' | '));
} catch (e) {
  check('the report test ran to the end', false, e && e.stack ? e.stack : String(e));
} finally {
  if (browser) await browser.close();
  fs.rmSync(dir, { recursive: true, force: true });
}
process.exit(finish());
