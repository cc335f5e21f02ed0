// Browser test of the dashboard's sweep views: a real `platoonlab serve` on a free
// loopback port with a temporary database, Debian's Chromium through playwright-core.
// Usage: node tests/web/sweep_browser.test.mjs <platoonlab binary> <web dir> <build dir>
// It submits a 1-D sweep study (hv.reaction_time_s.mean) and a 2-D one
// (hv.reaction_time_s.mean x platoon.headway.mean), opens the study view of each:
// the lines over the swept parameter (one per algorithm, CI bands, the numbers of
// the summary at the chosen MPR), the heatmap (one cell per sweep point, its
// numbers and CI widths the summary's), the paired-difference mode (the cells
// GET .../differences answers, one request); the compare view over two sweep
// points (/compare's answer); and a sensitivity study's tornado (kind
// "sensitivity", GET .../sensitivity: a bar per moved side). Screenshots
// go to <build dir>/artifacts/. Every request not to 127.0.0.1 is aborted.
// Prints one line per check and closes with "N passed, M failed"; exit 1 on failure.

import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

import { launchChromium, makeChecks, startServer, waitHealthy, sleep, waitStudy } from './harness.mjs';

const [binary, webDirArg, buildDirArg] = process.argv.slice(2);
if (!binary || !webDirArg || !buildDirArg) {
  console.error('usage: node sweep_browser.test.mjs <platoonlab binary> <web dir> <build dir>');
  process.exit(2);
}
const webDir = path.resolve(webDirArg);
const artifacts = path.join(path.resolve(buildDirArg), 'artifacts');
const RT = 'hv.reaction_time_s.mean';
const DELAY = 'platoon.headway.mean'; // the second swept key (a V2V latency barely moves these algorithms)

const { check, fail, finish } = makeChecks();

// The aria-labels of a chart's data marks of one type (Vega's SVG renderer
// labels each item with its encoded fields and tooltip).
async function markLabels(page, chart, type) {
  return page.$eval(`figure.chart[data-chart="${chart}"] .chart-canvas svg`, (svg, t) =>
    [...svg.querySelectorAll(`g.mark-${t}.role-mark > path`)].map((p) => p.getAttribute('aria-label') || ''), type);
}

// The numbers written in a chart's text marks (the heatmap's cells).
async function markTexts(page, chart) {
  return page.$eval(`figure.chart[data-chart="${chart}"] .chart-canvas svg`, (svg) =>
    [...svg.querySelectorAll('g.mark-text.role-mark > text')].map((t) => t.textContent));
}

async function counts(page, chart) {
  return page.$eval(`figure.chart[data-chart="${chart}"] .chart-canvas svg`, (svg) => ({
    line: svg.querySelectorAll('g.mark-line.role-mark > path').length,
    area: [...svg.querySelectorAll('g.mark-area.role-mark > path')].filter((p) => (p.getAttribute('d') || '').length > 10).length,
    symbol: svg.querySelectorAll('g.mark-symbol.role-mark > path').length,
    rect: svg.querySelectorAll('g.mark-rect.role-mark > path').length,
    text: svg.querySelectorAll('g.mark-text.role-mark > text').length,
  }));
}

// d3-format's '.5f' / '.3f' as the tooltips print them (a minus sign, U+2212, for negatives).
const fixed = (x, d) => Number(x).toFixed(d).replace('-', '\u2212');
// web/js/format.js formatNumber(x, 3), as the heatmap's cell labels.
function label3(x) {
  if (x === null || x === undefined) return '—';
  if (Number.isInteger(x)) return String(x);
  const a = Math.abs(x);
  if (a !== 0 && (a < 1e-3 || a >= 1e6)) return Number(x.toPrecision(3)).toExponential();
  return String(Number(x.toPrecision(3)));
}

async function rendered(page, chart, ms = 20000) {
  await page.waitForSelector(`figure.chart[data-chart="${chart}"][data-rendered="true"] .chart-canvas svg`, { timeout: ms });
}

async function shot(page, selector, file) {
  fs.mkdirSync(artifacts, { recursive: true });
  await page.mouse.move(1, 1); // no tooltip in the picture
  await (await page.$(selector)).screenshot({ path: path.join(artifacts, file) });
}

async function main() {
  const started = Date.now();
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'platoonlab-sweep-web-'));
  const { base, server, log: serverLog, stop: stopServer } = await startServer(binary, webDir, path.join(tmp, 't.sqlite'));
  let browser = null;
  const consoleErrors = [];
  const guard = setTimeout(async () => {
    fail('the sweep browser test finished within 150 s');
    try { await browser?.close(); } catch { /* closing anyway */ }
    await stopServer();
    finish();
    process.exit(1);
  }, 150000);

  try {
    await waitHealthy(base, server, 30000);
    const post = async (body) => {
      const res = await fetch(`${base}/api/v1/studies`, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
      return { status: res.status, data: await res.json().catch(() => null) };
    };
    // The studies of the README's figures (README.md, "Sweeps").
    const one = await post({ name: 'reaction time sweep', algorithms: ['SD', 'DB'], mpr: [0, 0.5, 1], iterations: 200, seed: 42,
      sweep: [{ key: RT, from: 0.6, to: 1.8, step: 0.3 }] });
    const two = await post({ name: 'reaction time x headway', algorithms: ['SD', 'DB'], mpr: [0.5], iterations: 200, seed: 42,
      sweep: [{ key: RT, from: 0.8, to: 1.6, step: 0.2 }, { key: DELAY, values: [1.5, 2, 2.5, 3] }] });
    check('a 1-D and a 2-D sweep study are accepted', one.status === 201 && two.status === 201, JSON.stringify([one, two]));
    const sens = await post({ kind: 'sensitivity', name: 'how sensitive is SD?', algorithm: 'SD', mpr: 0.5, iterations: 100, seed: 42,
      keys: [RT, 'icv.comm_delay_steps', 'platoon.headway.mean'], params: { 'icv.comm_delay_steps': 0 } });
    const [s1, s2] = [await waitStudy(base, one.data.id, 60000), await waitStudy(base, two.data.id, 60000)];
    check('both sweep studies finish successfully', s1.status === 'successful' && s2.status === 'successful', `${s1.status} ${s2.status}`);
    const sum1 = await (await fetch(`${base}/api/v1/studies/${s1.id}/summary?schema=2`)).json();
    const sum2 = await (await fetch(`${base}/api/v1/studies/${s2.id}/summary?schema=2`)).json();

    browser = await launchChromium(webDir);
    const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
    const outside = [];
    await context.route('**/*', (route) => {
      const u = new URL(route.request().url());
      if (u.hostname === '127.0.0.1') return route.continue();
      outside.push(u.href);
      return route.abort();
    });
    const page = await context.newPage();
    page.on('console', (msg) => { if (msg.type() === 'error') consoleErrors.push(msg.text()); });
    page.on('pageerror', (err) => consoleErrors.push(`pageerror: ${err.message}`));
    const requests = [];
    page.on('request', (r) => requests.push(r.url()));

    // ---- 1-D: lines over the swept parameter at the chosen MPR.
    await page.goto(`${base}/#/studies/${s1.id}`);
    await rendered(page, 'sweep-lines');
    const xs = [...new Set(sum1.points.map((p) => p.sweep[RT]))];
    let c = await counts(page, 'sweep-lines');
    check('1-D: one line and one CI band per algorithm, a point per swept value', c.line === 2 && c.area === 2 && c.symbol === 2 * xs.length,
      JSON.stringify(c));
    check('1-D: no heatmap for one swept parameter', await page.$eval('#sweep-heatmap-box', (e) => e.hidden));
    const linesMatch = async (mpr) => {
      const labels = await markLabels(page, 'sweep-lines', 'symbol');
      const want = sum1.points.filter((p) => Math.abs(p.mpr - mpr) < 1e-9);
      const missing = want.filter((p) => !labels.some((l) => l.includes(`algorithm: ${p.algorithm}`)
        && l.includes(`${RT}: ${p.sweep[RT]}`) && l.includes(`crash rate: ${fixed(p.crash_rate, 5)}`)
        && l.includes(`CI95 low: ${fixed(p.crash_rate_ci95[0], 5)}`)));
      return { ok: want.length === labels.length && missing.length === 0, detail: `${missing.length} of ${want.length} missing; ${labels[0]}` };
    };
    let m = await linesMatch(0.5);
    check('1-D: every point of the lines is the summary\'s crash rate and CI at MPR 0.5', m.ok, m.detail);
    await shot(page, 'figure.chart[data-chart="sweep-lines"]', 'sweep-lines.png');
    await page.selectOption('#sweep-mpr', '1');
    await page.waitForFunction(() => document.querySelector('figure.chart[data-chart="sweep-lines"] svg[aria-label]')?.closest('figure')
      .querySelector('.chart-canvas').textContent.includes('MPR 1'), null, { timeout: 10000 });
    m = await linesMatch(1);
    check('1-D: choosing MPR 1 draws the summary\'s numbers at MPR 1', m.ok, m.detail);
    // The figures vs MPR are those of one sweep point (the first, then the one chosen).
    const atPoint = async (rt) => {
      const labels = await markLabels(page, 'crash-rate', 'symbol');
      const want = sum1.points.filter((p) => Math.abs(p.sweep[RT] - rt) < 1e-9);
      const missing = want.filter((p) => !labels.some((l) => l.includes(`algorithm: ${p.algorithm}`) && l.includes(`MPR: ${p.mpr}`)
        && Math.abs(Number((/crash rate: ([-0-9.e]+)/.exec(l) || [])[1]) - p.crash_rate) < 1e-5));
      return { ok: labels.length === want.length && !missing.length, detail: `${labels.length} marks, ${missing.length} of ${want.length} missing; ${labels[0]}` };
    };
    let at = await atPoint(xs[0]);
    check('sweep study: the crash rate vs MPR is that of the first sweep point', at.ok, at.detail);
    await page.selectOption('#sweep-at-0', String(xs[xs.length - 1]));
    for (let i = 0; i < 40; i++) { // the chart redraws asynchronously
      at = await atPoint(xs[xs.length - 1]);
      if (at.ok) break;
      await sleep(250);
    }
    check('sweep study: choosing another sweep point redraws the figures vs MPR with its numbers', at.ok, at.detail);
    await page.selectOption('#sweep-measure', 'ssm.tet_s');
    await page.waitForFunction(() => document.querySelector('figure.chart[data-chart="sweep-lines"] .chart-canvas').textContent.includes('TET'), null, { timeout: 10000 });
    c = await counts(page, 'sweep-lines');
    check('1-D: a safety measure of summary/2 (TET) as lines with CI bands', c.line === 2 && c.area === 2, JSON.stringify(c));

    // ---- 2-D: the heatmap, its numbers and CI widths, the paired-difference mode.
    await page.goto(`${base}/#/studies/${s2.id}`);
    await rendered(page, 'sweep-heatmap');
    const cells = sum2.points.filter((p) => p.algorithm === 'SD');
    c = await counts(page, 'sweep-heatmap');
    check('2-D: one heatmap cell and label per sweep point', c.rect === cells.length && c.text === cells.length, `${JSON.stringify(c)} for ${cells.length}`);
    const heatLabels = await markLabels(page, 'sweep-heatmap', 'rect');
    const cellMiss = cells.filter((p) => !heatLabels.some((l) => l.includes(`${RT}: ${p.sweep[RT]}`) && l.includes(`${DELAY}: ${p.sweep[DELAY]}`)
      && l.includes(`CI95 low: ${fixed(p.crash_rate_ci95[0], 5)}`)
      && l.includes(`CI95 width: ${fixed(p.crash_rate_ci95[1] - p.crash_rate_ci95[0], 5)}`)
      && Math.abs(Number((/crash rate: ([-0-9.e]+)/.exec(l) || [])[1]) - p.crash_rate) < 1e-5));
    check('2-D: every cell is the summary\'s crash rate with its CI width on hover', cellMiss.length === 0, `${cellMiss.length} missing; ${heatLabels[0]}`);
    const texts = await markTexts(page, 'sweep-heatmap');
    check('2-D: the cells\' labels are the summary\'s numbers', cells.every((p) => texts.includes(label3(p.crash_rate))), texts.slice(0, 4).join(' | '));
    await page.hover('figure.chart[data-chart="sweep-heatmap"] g.mark-text.role-mark > text >> nth=0');
    const tip = await page.waitForSelector('#vg-tooltip-element.visible', { timeout: 5000 }).then((e) => e.textContent()).catch(() => '');
    check('2-D: hovering a cell shows its CI width', tip.includes('CI95 width'), tip.slice(0, 200));
    await shot(page, 'figure.chart[data-chart="sweep-heatmap"]', 'sweep-heatmap.png');
    c = await counts(page, 'sweep-lines');
    check('2-D: the lines over the first key at the chosen value of the second', c.line === 2, JSON.stringify(c));

    // energy: another measure, other colours and labels
    await page.selectOption('#sweep-measure', 'mean_energy_loss_per_iteration_kj');
    await page.waitForFunction(() => document.querySelector('figure.chart[data-chart="sweep-heatmap"] .chart-canvas').textContent.includes('energy loss'), null, { timeout: 10000 });
    const eTexts = await markTexts(page, 'sweep-heatmap');
    check('2-D: the energy heatmap\'s labels are the summary\'s', cells.every((p) => eTexts.includes(label3(p.mean_energy_loss_per_iteration_kj))), eTexts.slice(0, 4).join(' | '));

    // Paired-difference mode: one /differences request for every cell.
    await page.selectOption('#sweep-measure', 'crash_rate');
    const before = requests.filter((u) => u.includes('/differences')).length;
    await page.check('#sweep-diff');
    await page.waitForSelector('figure.chart[data-chart="sweep-heatmap"][data-mode="difference"]', { timeout: 10000 });
    await page.waitForFunction(() => document.querySelector('figure.chart[data-chart="sweep-heatmap"] .chart-canvas').textContent.includes('− baseline'), null, { timeout: 15000 });
    const diffRequests = requests.filter((u) => u.includes('/differences')).slice(before);
    check('difference mode: one request for all the cells (no request per cell)', diffRequests.length === 1
      && !requests.some((u) => u.includes('/compare?')), diffRequests.join(' '));
    const baseline = `SD@0.5@${RT}=0.8@${DELAY}=1.5`;
    const diffDoc = await (await fetch(`${base}/api/v1/studies/${s2.id}/differences?baseline=${encodeURIComponent(baseline)}&metric=crash_rate&algorithm=SD&mpr=0.5`)).json();
    c = await counts(page, 'sweep-heatmap');
    check('difference mode: a cell per point and the baseline outlined', c.rect === cells.length + 1 && c.text === cells.length, JSON.stringify(c));
    const dTexts = await markTexts(page, 'sweep-heatmap');
    check('difference mode: the cells are the server\'s paired differences to the baseline',
      diffDoc.points.length === cells.length && diffDoc.points.every((p) => dTexts.includes(label3(p.difference))), dTexts.slice(0, 6).join(' | '));
    const dLabels = await markLabels(page, 'sweep-heatmap', 'rect');
    const some = diffDoc.points.find((p) => p.point !== baseline && p.ci95);
    const cmp = await (await fetch(`${base}/api/v1/studies/${s2.id}/compare?a=${encodeURIComponent(some.point)}&b=${encodeURIComponent(baseline)}`)).json();
    check('difference mode: a cell\'s difference is /compare\'s of that point and the baseline',
      dLabels.some((l) => l.includes(`difference: ${fixed(cmp.difference, 5)}`) && l.includes(`CI95 low: ${fixed(cmp.ci95[0], 5)}`)),
      `${some.point}: ${cmp.difference}`);
    await shot(page, 'figure.chart[data-chart="sweep-heatmap"]', 'sweep-heatmap-difference.png');
    await page.selectOption('#sweep-baseline-x', '1.2');
    await page.waitForFunction(() => document.querySelector('#sweep-diff-note').textContent.includes('1.2'), null, { timeout: 15000 });
    check('difference mode: another baseline, another request', requests.filter((u) => u.includes('/differences')).length - before === 2);
    await page.selectOption('#sweep-measure', 'ssm.tet_s');
    const note = await page.textContent('#sweep-diff-note');
    check('difference mode: a measure the server does not pair says so', note.includes('no paired difference'), note);
    await page.uncheck('#sweep-diff');
    await page.waitForSelector('figure.chart[data-chart="sweep-heatmap"][data-mode="value"]', { timeout: 10000 });

    // ---- The compare view over two sweep points.
    const a = `DB@0.5@${RT}=1.6@${DELAY}=3`;
    const b = `SD@0.5@${RT}=0.8@${DELAY}=1.5`;
    await page.goto(`${base}/#/compare?ids=${s2.id}`);
    await page.waitForSelector('#compare-points-form', { timeout: 15000 });
    await page.selectOption('#point-a-algorithm', 'DB');
    await page.selectOption('#point-a-sweep-0', '1.6');
    await page.selectOption('#point-a-sweep-1', '3');
    await page.selectOption('#point-b-algorithm', 'SD');
    await page.selectOption('#point-b-sweep-0', '0.8');
    await page.selectOption('#point-b-sweep-1', '1.5');
    await page.click('#compare-points-form button[type=submit]');
    await page.waitForSelector('#compare-points-table', { timeout: 15000 });
    const shown = await page.$eval('#compare-points-table', (t) => Object.fromEntries([...t.querySelectorAll('td[data-field]')].map((d) => [d.dataset.field, d.textContent])));
    const want = await (await fetch(`${base}/api/v1/studies/${s2.id}/compare?a=${encodeURIComponent(a)}&b=${encodeURIComponent(b)}&metric=crash_rate`)).json();
    check('compare view: two sweep points picked, /compare\'s answer shown', shown.a === a && shown.b === b && shown.n === String(want.n)
      && Number(shown.difference) === Number(want.difference.toPrecision(4)), `${JSON.stringify(shown)} vs ${JSON.stringify(want)}`);
    check('compare view: nothing but the answer below the table', !(await page.textContent('#compare-points-result')).includes('null'));
    check('compare view: the points are kept in the URL', decodeURIComponent(await page.evaluate(() => location.hash)).includes(`a=${a}`));
    await shot(page, '#compare-points', 'compare-points.png');

    // ---- A sensitivity study's tornado (the server's sensitivity studies).
    if (!check('tornado: the sensitivity study is accepted (201)', sens.status === 201, `${sens.status}: ${JSON.stringify(sens.data).slice(0, 160)}`)) {
      // nothing to draw
    } else {
      const s3 = await waitStudy(base, sens.data.id, 60000);
      const r = await fetch(`${base}/api/v1/studies/${s3.id}/sensitivity`);
      if (!check('tornado: GET .../sensitivity answers 200', r.status === 200, `${r.status}`)) {
        // nothing to draw
      } else {
        const doc = await r.json();
        await page.goto(`${base}/#/studies/${s3.id}`);
        await rendered(page, 'tornado-crash_rate', 30000);
        await rendered(page, 'tornado-mean_energy_loss_per_iteration_kj', 30000);
        const sides = doc.parameters.reduce((n, p) => n + (p.down ? 1 : 0) + (p.up ? 1 : 0), 0);
        c = await counts(page, 'tornado-crash_rate');
        check('tornado: a bar per moved side of each parameter', c.rect === sides, `${JSON.stringify(c)} for ${sides}`);
        const oneSided = doc.parameters.filter((p) => p.one_sided);
        const svgText = await page.textContent('figure.chart[data-chart="tornado-crash_rate"] .chart-canvas');
        check('tornado: the one-sided parameters are marked', oneSided.every((p) => svgText.includes(`${p.key} (one-sided)`)), oneSided.map((p) => p.key).join(','));
        await shot(page, '#fig-tornado', 'tornado.png');
      }
    }
    // A study that is not a sensitivity study shows no tornado.
    check('no tornado section for a sweep study', await page.goto(`${base}/#/studies/${s1.id}`).then(() => rendered(page, 'sweep-lines'))
      .then(() => page.$eval('#fig-tornado', (e) => e.hidden)));

    check('no request left 127.0.0.1', outside.length === 0, outside.join(' '));
    check('the page logged no console error', consoleErrors.length === 0, consoleErrors.join(' | '));
    console.log(`# sweep browser test: ${((Date.now() - started) / 1000).toFixed(1)} s`);
  } catch (e) {
    fail(`the sweep browser test ran to its end: ${e && e.stack ? e.stack : e}`);
    console.log(`# page errors: ${consoleErrors.join(' | ')}`);
    if (process.env.DEBUG_SWEEP) console.log(await browser?.contexts()[0]?.pages()[0]?.evaluate(() => `${document.querySelector('#notices')?.textContent} ${document.querySelector('#fig-sweep')?.outerHTML.slice(0, 1500)}`));
    console.log(serverLog().slice(-1500));
  } finally {
    clearTimeout(guard);
    try { await browser?.close(); } catch { /* closing anyway */ }
    await stopServer();
    fs.rmSync(tmp, { recursive: true, force: true });
  }
  process.exit(finish());
}

main();
