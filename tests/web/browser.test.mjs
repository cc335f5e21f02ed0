// Browser test of the dashboard: a real `platoonlab serve` on a free loopback port
// with a temporary database, driven by Debian's Chromium through playwright-core.
// Usage: node tests/web/browser.test.mjs <platoonlab binary> <web dir> <build dir>
// Every request that is not to 127.0.0.1 is aborted (the page must work offline).
// Prints one line per check and closes with "N passed, M failed"; exit 1 on failure.

import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

import { launchChromium, makeChecks, startServer, waitHealthy, sleep } from './harness.mjs';

const [binary, webDirArg, buildDirArg] = process.argv.slice(2);
if (!binary || !webDirArg || !buildDirArg) {
  console.error('usage: node browser.test.mjs <platoonlab binary> <web dir> <build dir>');
  process.exit(2);
}
const webDir = path.resolve(webDirArg);
const buildDir = path.resolve(buildDirArg);
const artifacts = path.join(buildDir, 'artifacts');

const { check, fail, finish } = makeChecks();

// Data marks of a chart (Vega's SVG renderer puts them in g.role-mark groups):
// lines, areas, bars and symbols are <path>, rules are <line>.
async function markCounts(page, chart) {
  return page.$eval(`figure.chart[data-chart="${chart}"]`, (fig) => {
    const svg = fig.querySelector('.chart-canvas svg');
    if (!svg) return null;
    const count = (sel) => svg.querySelectorAll(sel).length;
    return {
      all: count('g.role-mark > path, g.role-mark > line'),
      line: count('g.mark-line.role-mark > path'),
      area: [...svg.querySelectorAll('g.mark-area.role-mark > path')].filter((p) => (p.getAttribute('d') || '').length > 10).length,
      rect: count('g.mark-rect.role-mark > path'),
      symbol: count('g.mark-symbol.role-mark > path'),
    };
  });
}

async function download(page, click) {
  const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 15000 }), click()]);
  const file = await dl.path();
  return { name: dl.suggestedFilename(), data: fs.readFileSync(file) };
}

async function main() {
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'platoonlab-web-'));
  const { base, server, log: serverLog, stop: stopServer } = await startServer(binary, webDir, path.join(tmp, 't.sqlite'));
  let browser = null;
  const guard = setTimeout(async () => {
    fail('the browser test finished within 240 s');
    try { await browser?.close(); } catch { /* closing anyway */ }
    await stopServer();
    finish();
    process.exit(1);
  }, 240000);

  try {
    await waitHealthy(base, server, 30000);
    check('server answers GET /healthz', true);

    browser = await launchChromium(webDir);
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
    const outside = [];
    await context.route('**/*', (route) => {
      const u = new URL(route.request().url());
      if (u.hostname === '127.0.0.1') return route.continue();
      outside.push(u.href);
      return route.abort();
    });
    const page = await context.newPage();
    const consoleErrors = [];
    page.on('console', (msg) => { if (msg.type() === 'error') consoleErrors.push(msg.text()); });
    page.on('pageerror', (err) => consoleErrors.push(`pageerror: ${err.message}`));

    // ---- New study: form generated from /algorithms, server validation shown at the field.
    const catalogue = await (await fetch(`${base}/api/v1/algorithms`)).json();
    await page.goto(`${base}/#/new`);
    await page.waitForSelector('#new-study', { timeout: 15000 });
    const algoNames = catalogue.algorithms.map((a) => a.name);
    check('form offers every algorithm', (await page.$$('#algorithms input[type=checkbox]')).length === algoNames.length,
      `algorithms ${algoNames.join(',')}`);
    const paramInputs = await page.$$('[data-param]');
    check('advanced section has one control per parameter', paramInputs.length === catalogue.parameters.length && paramInputs.length > 0,
      `${paramInputs.length} controls for ${catalogue.parameters.length} parameters`);
    const driverOptions = await page.evaluate(() => [...(document.getElementById('param-hv.model')?.options || [])].map((o) => o.value));
    check('the form offers hv.model with every driver model, the paper\'s first',
      driverOptions.join(',') === (catalogue.driver_models || []).map((d) => d.name).join(',') && driverOptions[0] === 'paper',
      `options ${driverOptions.join(',')}`);
    const unlabelled = await page.$$eval('#new-study input, #new-study select', (els) => els
      .filter((e) => !(e.labels && e.labels.length) && !e.getAttribute('aria-label')).map((e) => e.name || e.id));
    check('every form control has a label', unlabelled.length === 0, unlabelled.join(', '));

    // The "Reproduce the paper" preset fills in the paper's design (not submitted here).
    await page.click('#preset-paper');
    const preset = await page.evaluate(() => ({
      algorithms: [...document.querySelectorAll('#algorithms input[type=checkbox]:checked')].map((b) => b.value),
      mpr: document.getElementById('mpr').value, iterations: document.getElementById('iterations').value,
    }));
    check('the "Reproduce the paper" preset selects DB, SD, SMC, TKED at MPR 0:1:0.1 with 1000 iterations',
      preset.algorithms.join(',') === 'DB,SD,SMC,TKED' && preset.mpr === '0:1:0.1' && preset.iterations === '1000', JSON.stringify(preset));

    for (const a of algoNames) {
      const box = page.locator(`#algo-${a}`);
      if (['SD', 'DB'].includes(a)) await box.check(); else await box.uncheck();
    }
    await page.fill('#study-name', 'browser test');
    await page.fill('#mpr', '0, 0.5, 1');
    await page.fill('#iterations', '0');
    await page.fill('#seed', '7');
    await page.click('#new-study button[type=submit]');
    await page.waitForFunction(() => (document.getElementById('iterations-error')?.textContent || '').length > 0
      || (document.querySelector('.form-error')?.textContent || '').length > 0, null, { timeout: 10000 });
    const itErr = await page.textContent('#iterations-error');
    check('an invalid iteration count is flagged at its field with the server\'s message', itErr.trim().length > 0,
      `form error: ${await page.textContent('.form-error')}`);
    check('the invalid field is marked aria-invalid', (await page.getAttribute('#iterations', 'aria-invalid')) === 'true');
    // Chromium logs the deliberate 4xx answer as "Failed to load resource"; only that is expected.
    const unexpected = consoleErrors.filter((t) => !/Failed to load resource: the server responded with a status of 4\d\d/.test(t));
    consoleErrors.length = 0;
    consoleErrors.push(...unexpected);

    await page.fill('#iterations', '200');
    await page.click('#new-study button[type=submit]');
    await page.waitForFunction(() => /^#\/studies\/[^/]+$/.test(location.hash), null, { timeout: 15000 });
    const studyId = decodeURIComponent((await page.evaluate(() => location.hash)).split('/')[2]);
    check('submitting opens the study view', !!studyId, `hash ${await page.evaluate(() => location.hash)}`);

    // ---- Study view: progress bar reaches 100 %, every figure renders marks.
    await page.waitForFunction(() => {
      const p = document.querySelector('#study-progress progress');
      return p && Number(p.value) >= 100;
    }, null, { timeout: 120000, polling: 100 });
    check('progress bar reaches 100 %', (await page.textContent('#study-progress .progress-text')).startsWith('100 %'),
      await page.textContent('#study-progress .progress-text'));
    const study = await (await fetch(`${base}/api/v1/studies/${encodeURIComponent(studyId)}`)).json();
    check('the study finished successfully', study.status === 'successful', `status ${study.status}, error ${study.error}`);
    const summary = await (await fetch(`${base}/api/v1/studies/${encodeURIComponent(studyId)}/summary?schema=2`)).json();
    const points = summary.points || [];
    check('summary has one point per algorithm and MPR', points.length === 6, `${points.length} points`);

    await page.waitForFunction((n) => {
      const figs = [...document.querySelectorAll('figure.chart')];
      return figs.length >= n && figs.every((f) => f.dataset.rendered === 'true') && document.querySelector('#numbers tbody tr');
    }, 6, { timeout: 30000 });
    await page.waitForFunction(() => document.querySelector('.figures')?.dataset.partial === 'false', null, { timeout: 15000 });
    const charts = await page.$$eval('figure.chart', (fs2) => fs2.map((f) => f.dataset.chart));
    const expected = ['crash-rate', 'energy', 'crash-by-car-SD', 'crash-by-car-DB', 'crash-location'];
    check('study view has every figure', expected.every((c) => charts.includes(c)) && charts.some((c) => c.startsWith('energy-histogram-')),
      `charts: ${charts.join(', ')}`);
    for (const c of charts) {
      const m = await markCounts(page, c);
      check(`figure ${c} renders marks`, m && m.all > 0, JSON.stringify(m));
    }
    // The surrogate safety measures (summary/2): a chart per measure, a line per algorithm.
    const ssmCharts = ['tet_s', 'tit_s2', 'drac_max_mps2', 'mttc_min_s', 'delta_v_front_mps', 'delta_v_rear_mps', 'injury_risk'].map((k) => `ssm-${k}`);
    check('study view has a chart per safety measure and one by car position',
      ssmCharts.every((c) => charts.includes(c)) && charts.includes('ssm-by-car'), `charts: ${charts.join(', ')}`);
    for (const c of ['ssm-tet_s', 'ssm-drac_max_mps2']) {
      const m = await markCounts(page, c);
      check(`${c}: one line per algorithm`, m && m.line === 2, JSON.stringify(m));
    }
    const ssmBars = await markCounts(page, 'ssm-by-car');
    check('ssm-by-car: bars for the recorded crashes', ssmBars && ssmBars.rect > 0, JSON.stringify(ssmBars));
    const rate = await markCounts(page, 'crash-rate');
    check('crash-rate figure: one line per algorithm', rate.line === 2, JSON.stringify(rate));
    check('crash-rate figure: the 95 % CI band exists as an area mark', rate.area >= 1, JSON.stringify(rate));
    const byCar = await markCounts(page, 'crash-by-car-SD');
    check('crashes-by-car figure: one line per MPR', byCar.line === 3, JSON.stringify(byCar));
    const hist = charts.filter((c) => c.startsWith('energy-histogram-'));
    for (const c of hist) {
      const m = await markCounts(page, c);
      const mpr = Number(c.slice('energy-histogram-'.length));
      const bins = points.filter((p) => Math.abs(p.mpr - mpr) < 1e-9)
        .reduce((n, p) => n + ((p.energy_histogram && p.energy_histogram.counts) || []).length, 0);
      const algs = points.filter((p) => Math.abs(p.mpr - mpr) < 1e-9).length;
      check(`histogram ${c}: bars in whole groups, at most one per bin and algorithm`,
        m.rect > 0 && m.rect <= bins && m.rect % algs === 0, `${m.rect} bars, ${bins} bins, ${algs} algorithms`);
    }
    const rows = await page.$$eval('#numbers tbody tr', (trs) => trs.length);
    check('the table has a row per summary point', rows === points.length, `${rows} rows`);
    const paramRows = await page.$$eval('#parameters tbody tr', (trs) => trs.length);
    check('resolved parameters are listed', paramRows > 0, `${paramRows} rows`);

    // ---- Exports.
    const svg = await download(page, () => page.click('figure.chart[data-chart="crash-rate"] button:text-is("SVG")'));
    const svgText = svg.data.toString('utf8');
    check('SVG export is a non-empty SVG', svgText.trimStart().startsWith('<svg') && svgText.includes('</svg>') && /<path/.test(svgText),
      `${svg.name}, ${svg.data.length} bytes`);
    const png = await download(page, () => page.click('figure.chart[data-chart="energy"] button:text-is("PNG")'));
    check('PNG export is a PNG image', png.data.length > 1000 && png.data.subarray(0, 8).equals(Buffer.from([137, 80, 78, 71, 13, 10, 26, 10])),
      `${png.name}, ${png.data.length} bytes`);
    const csv = await download(page, () => page.click('button:text-is("Download summary (CSV)")'));
    const csvLines = csv.data.toString('utf8').trim().split(/\r?\n/);
    check('CSV download: header and one line per point', csvLines.length === points.length + 1 && csvLines[0].split(',').includes('crash_rate'),
      `${csvLines.length} lines, header ${csvLines[0].slice(0, 80)}`);
    const json = await download(page, () => page.click('button:text-is("Download summary (JSON)")'));
    let jsonOk = false;
    try { jsonOk = JSON.stringify(JSON.parse(json.data.toString('utf8')).points) === JSON.stringify(points); } catch { jsonOk = false; }
    check('JSON download equals the server\'s summary', jsonOk);

    await page.evaluate(() => { document.activeElement?.blur(); window.scrollTo(0, 0); });
    await page.mouse.move(1, 799);
    fs.mkdirSync(artifacts, { recursive: true });
    const shot = path.join(artifacts, 'study-view.png');
    // The top of the page: header, trends, crashes by car (the README's picture).
    const height = Math.min(1400, await page.evaluate(() => document.documentElement.scrollHeight));
    await page.screenshot({ path: shot, fullPage: true, clip: { x: 0, y: 0, width: 1280, height } });
    check('screenshot saved', fs.statSync(shot).size > 10000, shot);

    // ---- Narrow window: nothing sticks out sideways (wide tables scroll in their box).
    await page.setViewportSize({ width: 420, height: 800 });
    await sleep(500);
    const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    check('study view fits a 420 px wide window', overflow <= 1, `${overflow} px too wide`);
    await page.setViewportSize({ width: 1280, height: 800 });

    // ---- Keyboard: the export buttons are reachable with Tab.
    await page.goto(`${base}/#/studies/${encodeURIComponent(studyId)}`);
    await page.waitForSelector('figure.chart[data-rendered="true"] button');
    let reached = false;
    for (let i = 0; i < 60 && !reached; i++) {
      await page.keyboard.press('Tab');
      reached = await page.evaluate(() => !!document.activeElement?.closest('figure.chart') && document.activeElement.tagName === 'BUTTON');
    }
    check('a chart export button is reachable with the keyboard', reached);

    // ---- Paper view: the claims table (stored when the study finished) and every figure.
    let claimsRes = null;
    for (const end = Date.now() + 20000; Date.now() < end; await sleep(100)) {
      claimsRes = await fetch(`${base}/api/v1/studies/${encodeURIComponent(studyId)}/claims`);
      if (claimsRes.status !== 503) break;
    }
    const claimsDoc = await claimsRes.json();
    check('the finished study has its claims', claimsRes.status === 200 && claimsDoc.schema === 'platoonlab.claims/1',
      `${claimsRes.status} ${JSON.stringify(claimsDoc).slice(0, 200)}`);
    await page.click('a:text-is("The paper\'s claims")');
    await page.waitForFunction(() => /\/paper$/.test(location.hash), null, { timeout: 5000 });
    await page.waitForSelector('#claims table tbody tr', { timeout: 20000 });
    await page.waitForFunction(() => {
      const figs = [...document.querySelectorAll('#paper-figures figure.chart')];
      return figs.length > 0 && figs.every((f) => f.dataset.rendered === 'true');
    }, null, { timeout: 30000 });
    const claimRows = await page.$$eval('#claims tbody tr', (trs) => trs.map((tr) => ({ id: tr.dataset.claim, verdict: tr.dataset.verdict })));
    check('Paper view: one table row per claim, with its verdict', claimRows.length === claimsDoc.claims.length && claimRows.length === 14
      && claimRows.every((r, i) => r.id === String(claimsDoc.claims[i].id) && r.verdict === claimsDoc.claims[i].verdict),
    JSON.stringify(claimRows));
    check('Paper view: a study without TKED leaves claim 5 not covered', claimRows.find((r) => r.id === '5')?.verdict === 'not_covered');
    const paperCharts = await page.$$eval('#paper-figures figure.chart', (fs2) => fs2.map((f) => f.dataset.chart));
    const paperExpected = ['paper-by-car-SD', 'paper-by-car-DB', 'paper-crash-rate', 'paper-energy', 'paper-histogram-0.5', 'paper-location-0.5'];
    check('Paper view has every figure of the paper (MPR 0.5 is the study\'s one of 0.2/0.5/0.8)',
      paperExpected.every((c) => paperCharts.includes(c)) && paperCharts.length === paperExpected.length, `charts: ${paperCharts.join(', ')}`);
    for (const c of paperCharts) {
      const m = await markCounts(page, c);
      check(`Paper figure ${c} is drawn`, m && m.all > 0, JSON.stringify(m));
    }
    const loc = await markCounts(page, 'paper-location-0.5');
    check('Paper view: crash location has a bar per car and algorithm', loc.rect === 2 * 10, JSON.stringify(loc));
    await page.setViewportSize({ width: 420, height: 800 });
    await sleep(500);
    const paperOverflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    check('Paper view fits a 420 px wide window (the claims table scrolls in its box)', paperOverflow <= 1, `${paperOverflow} px too wide`);
    await page.setViewportSize({ width: 1280, height: 800 });

    // ---- Studies list: the study with its progress, linked to its view.
    await page.goto(`${base}/#/studies`);
    const row = page.locator(`tr[data-study-id="${studyId}"]`);
    await row.waitFor({ timeout: 10000 });
    check('studies list shows the study as successful', (await row.locator('td.status-cell').textContent()) === 'successful');
    check('studies list shows its progress at 100 %', Number(await row.locator('progress').evaluate((p) => p.value)) === 100);
    check('studies list links the study to its view', (await row.locator('a').first().getAttribute('href')) === `#/studies/${encodeURIComponent(studyId)}`);

    // ---- Replay: one line per car in the space-time diagram and the speed profiles.
    await page.goto(`${base}/#/replay/${encodeURIComponent(studyId)}?algorithm=SD&mpr=0.5&iteration=3`);
    await page.waitForSelector('figure.chart[data-chart="space-time"][data-rendered="true"]', { timeout: 20000 });
    await page.waitForSelector('figure.chart[data-chart="speed"][data-rendered="true"]', { timeout: 20000 });
    const traj = await (await fetch(`${base}/api/v1/studies/${encodeURIComponent(studyId)}/trajectory?algorithm=SD&mpr=0.5&iteration=3`)).json();
    const nCars = (traj.cars || []).length;
    const st = await markCounts(page, 'space-time');
    check('space-time diagram: one line per car (11)', st.line === 11 && nCars === 11, `${st.line} lines, ${nCars} cars`);
    const sp = await markCounts(page, 'speed');
    check('speed profiles: one line per car', sp.line === nCars, `${sp.line} lines`);
    const crashesShown = st.symbol;
    check('space-time diagram marks every recorded crash', crashesShown === (traj.crashes || []).length,
      `${crashesShown} marks, ${(traj.crashes || []).length} crashes`);
    const dashed = await page.$$eval('figure.chart[data-chart="space-time"] g.mark-line.role-mark > path',
      (ps) => new Set(ps.map((p) => p.getAttribute('stroke-dasharray') || 'solid')).size);
    const types = new Set((traj.cars || []).filter((c) => c.car !== 1).map((c) => c.type));
    check('HV and ICV lines are styled apart', types.size < 2 || dashed >= 2, `${dashed} dash styles for types ${[...types]}`);

    // ---- A longer study: charts fill in while it runs, the bar moves, cancel stops it.
    const slow = algoNames.includes('TKED') ? 'TKED' : algoNames[0];
    const resLong = await fetch(`${base}/api/v1/studies`, {
      method: 'POST', headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify({ name: 'browser test, long', algorithms: [slow], mpr: [0.2, 0.5, 0.8], iterations: slow === 'TKED' ? 3000 : 200000, seed: 11 }),
    });
    const long = await resLong.json();
    check('long study accepted', resLong.status === 201, `${resLong.status} ${JSON.stringify(long).slice(0, 200)}`);
    await page.goto(`${base}/#/studies/${encodeURIComponent(long.id)}`);
    // Before the first chunk the partial summary has no points: wait for drawn marks.
    await page.waitForFunction(() => document.querySelector('.figures')?.dataset.partial === 'true'
      && document.querySelectorAll('figure.chart[data-chart="crash-rate"] svg g.role-mark > path').length > 0, null, { timeout: 30000 });
    const p1 = await page.$eval('#study-progress progress', (p) => Number(p.value));
    const m1 = await markCounts(page, 'crash-rate');
    check('charts fill in while the study runs', p1 < 100 && m1.all > 0, `progress ${p1}, marks ${JSON.stringify(m1)}`);
    let p2 = p1;
    try {
      await page.waitForFunction((v) => Number(document.querySelector('#study-progress progress').value) > v, p1, { timeout: 20000 });
      p2 = await page.$eval('#study-progress progress', (p) => Number(p.value));
    } catch { /* reported below */ }
    check('the progress bar moves while the study runs', p2 > p1, `${p1} -> ${p2}`);
    await page.click('button:text-is("Cancel study")');
    await page.waitForFunction(() => /dismissed/.test(document.querySelector('dl.meta')?.textContent || ''), null, { timeout: 20000 });
    const longAfter = await (await fetch(`${base}/api/v1/studies/${encodeURIComponent(long.id)}`)).json();
    check('cancel from the study view dismisses the study', longAfter.status === 'dismissed', `status ${longAfter.status}`);
    check('the cancel button goes away once dismissed', await page.locator('button:text-is("Cancel study")').isHidden());

    // ---- Compare: a second study with one parameter changed, on the same axes.
    const param = catalogue.parameters.find((p) => p.key === 'sd.time_headway_s')
      || catalogue.parameters.find((p) => p.kind === 'real' && Number.isFinite(p.min) && Number.isFinite(p.max));
    const changed = param.default < param.max ? (param.default + param.max) / 2 : (param.default + param.min) / 2;
    const res2 = await fetch(`${base}/api/v1/studies`, {
      method: 'POST', headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify({ name: 'browser test, changed', algorithms: ['SD', 'DB'], mpr: [0, 0.5, 1], iterations: 100, seed: 7, params: { [param.key]: changed } }),
    });
    const study2 = await res2.json();
    check('second study accepted', res2.status === 201, `${res2.status} ${JSON.stringify(study2).slice(0, 200)}`);
    const end2 = Date.now() + 60000;
    let s2 = study2;
    while (s2.status !== 'successful' && Date.now() < end2) {
      await sleep(200);
      s2 = await (await fetch(`${base}/api/v1/studies/${encodeURIComponent(study2.id)}`)).json();
    }
    await page.goto(`${base}/#/compare?ids=${encodeURIComponent(studyId)},${encodeURIComponent(study2.id)}`);
    await page.waitForSelector('figure.chart[data-chart="compare-crash-location"][data-rendered="true"]', { timeout: 20000 });
    await page.waitForSelector('figure.chart[data-chart="compare-crash-rate"][data-rendered="true"]', { timeout: 20000 });
    const cmp = await markCounts(page, 'compare-crash-rate');
    check('compare: one crash-rate line per study and algorithm', cmp.line === 4, JSON.stringify(cmp));
    await page.waitForSelector('figure.chart[data-chart="compare-ssm-tit_s2"][data-rendered="true"]', { timeout: 20000 });
    const cmpTit = await markCounts(page, 'compare-ssm-tit_s2');
    check('compare: the safety measures overlaid, one TIT line per study and algorithm', cmpTit.line === 4, JSON.stringify(cmpTit));
    const diffText = await page.textContent('main');
    check('compare: the changed parameter is listed', diffText.includes(param.key), param.key);

    check('no request left 127.0.0.1', outside.length === 0, outside.slice(0, 5).join(' '));
    check('the page logged no console errors', consoleErrors.length === 0, consoleErrors.slice(0, 5).join(' | '));
  } catch (e) {
    check('browser test ran to the end', false, e && e.stack ? e.stack : String(e));
    const page = browser && browser.contexts()[0]?.pages()[0];
    if (page) {
      try {
        fs.mkdirSync(artifacts, { recursive: true });
        await page.screenshot({ path: path.join(artifacts, 'failure.png'), fullPage: true });
        console.log(`page at failure: ${page.url()}, screenshot ${path.join(artifacts, 'failure.png')}`);
        console.log(`charts: ${JSON.stringify(await page.$$eval('figure.chart', (f) => f.map((x) => `${x.dataset.chart}:${x.dataset.rendered}`)))}`);
      } catch { /* the page is gone */ }
    }
    if (serverLog()) console.log(`--- server log (last 3000 chars) ---\n${serverLog().slice(-3000)}`);
  } finally {
    clearTimeout(guard);
    try { await browser?.close(); } catch { /* already gone */ }
    await stopServer();
    fs.rmSync(tmp, { recursive: true, force: true });
  }
  process.exit(finish());
}

main();
