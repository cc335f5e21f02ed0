// View "Study" (#/studies/{id}): status and progress, the paper's figures from the
// summary — (a) crashes by car per MPR, (b) crash rate vs MPR with its CI band,
// (c) energy loss vs MPR, (d) energy-per-crash histograms at chosen MPRs, (e) crash
// location by algorithm at one MPR, (f) the surrogate safety measures of summary/2
// vs MPR and the crash measures by car position — the table of every number, the resolved
// parameters, and JSON/CSV downloads. While the study runs the summary is polled
// with If-None-Match and the charts fill in.

import { getStudy, getSummary, cancelStudy, ApiError } from '../api.js';
import { formatMpr, formatNumber, sameMpr } from '../format.js';
import { replayHash, compareHash, paperHash } from '../routes.js';
import { isActive, progressOf, progressLabel } from '../study_status.js';
import { algorithmsOf, mprsOf, defaultMprChoices } from '../summary.js';
import { crashByCarSpec, crashRateSpec, energySpec, histogramSpec, crashLocationSpec } from '../specs/study.js';
import { SSM_MEASURES, SSM_CRASH_MEASURES, hasSsm, unrecordedPoints, ssmSpec, ssmByCarSpec } from '../specs/ssm.js';
import { summaryTable, flattenConfig, configValueText } from '../tables.js';
import { summaryCsv } from '../downloads.js';
import { ChartSlot, download } from '../charts.js';
import { h, clear, errorBox, formatTime, progressBar, setProgress, poller } from '../dom.js';
import { mountSweep } from './sweep_section.js';
import { mountTornado } from './tornado_section.js';

export function render(root, route, ctx) {
  const id = route.id;
  ctx.setTitle(`Study ${id}`);
  const title = h('h2', {}, `Study #${id}`);
  const meta = h('dl', { class: 'meta' });
  const pb = progressBar(0, 'Study progress');
  pb.wrap.id = 'study-progress';
  const stateLine = h('p', { class: 'status', 'aria-live': 'polite' });
  const cancelBtn = h('button', { type: 'button', class: 'danger', hidden: true }, 'Cancel study');
  const jsonBtn = h('button', { type: 'button', disabled: true }, 'Download summary (JSON)');
  const csvBtn = h('button', { type: 'button', disabled: true }, 'Download summary (CSV)');
  const replayLink = h('a', { class: 'button', href: replayHash(id) }, 'Replay an iteration');
  const compareLink = h('a', { class: 'button', href: compareHash([id]) }, 'Compare with other studies or two points');
  const paperLink = h('a', { class: 'button', href: paperHash(id) }, 'The paper\'s claims');
  const problems = h('div', { class: 'problems' });
  root.append(title, meta, pb.wrap, stateLine,
    h('div', { class: 'actions' }, cancelBtn, jsonBtn, csvBtn, replayLink, compareLink, paperLink), problems);

  const figures = h('section', { class: 'figures', 'aria-label': 'Figures' });
  const byCarSection = h('section', { class: 'figure-group', id: 'fig-by-car' },
    h('h3', {}, 'Crashes at each car position, by MPR'));
  const byCarGrid = h('div', { class: 'chart-grid' });
  byCarSection.append(byCarGrid);
  const trendSection = h('section', { class: 'figure-group', id: 'fig-trends' },
    h('h3', {}, 'Crash rate and energy loss vs MPR'));
  const trendGrid = h('div', { class: 'chart-grid' });
  trendSection.append(trendGrid);

  const histSection = h('section', { class: 'figure-group', id: 'fig-histograms' },
    h('h3', {}, 'Energy loss per crash'));
  const histChoices = h('fieldset', { class: 'inline-choices' }, h('legend', {}, 'MPRs shown'));
  const histGrid = h('div', { class: 'chart-grid' });
  histSection.append(histChoices, histGrid);

  const locSection = h('section', { class: 'figure-group', id: 'fig-location' },
    h('h3', {}, 'Crash location in the platoon'));
  const locSelect = h('select', { id: 'location-mpr' });
  const locGrid = h('div', { class: 'chart-grid wide' });
  locSection.append(h('div', { class: 'inline-choices' }, h('label', { for: 'location-mpr' }, 'MPR'), locSelect), locGrid);

  // (f) The surrogate safety measures (summary/2).
  const ssmSection = h('section', { class: 'figure-group', id: 'fig-ssm' },
    h('h3', {}, 'Surrogate safety measures'));
  const ssmNote = h('p', { class: 'status', id: 'ssm-note', hidden: true });
  const ssmGrid = h('div', { class: 'chart-grid' });
  const ssmMprSelect = h('select', { id: 'ssm-mpr' });
  const ssmMeasureSelect = h('select', { id: 'ssm-measure' },
    SSM_CRASH_MEASURES.map((m) => h('option', { value: m.key }, m.label)));
  const ssmCarGrid = h('div', { class: 'chart-grid wide' });
  ssmSection.append(ssmNote, ssmGrid, h('div', { class: 'inline-choices' },
    h('label', { for: 'ssm-measure' }, 'By car position:'), ssmMeasureSelect,
    h('label', { for: 'ssm-mpr' }, 'MPR'), ssmMprSelect), ssmCarGrid);
  ssmSection.hidden = true;

  const tableSection = h('section', { class: 'figure-group', id: 'numbers' }, h('h3', {}, 'Every number'));
  const tableWrap = h('div', { class: 'table-wrap' });
  tableSection.append(tableWrap);
  const paramSummary = h('summary', {}, 'Resolved parameters');
  const paramSection = h('details', { class: 'figure-group advanced', id: 'parameters' }, paramSummary);
  const paramWrap = h('div', { class: 'table-wrap' });
  paramSection.append(paramWrap);
  figures.append(trendSection, byCarSection, histSection, locSection, ssmSection, tableSection, paramSection);
  figures.hidden = true;
  const waiting = h('p', { class: 'status' }, 'Waiting for the first results…');
  root.append(waiting, figures);

  const onChartError = (e) => ctx.reportError(e, 'A chart failed to render');
  const crashRate = new ChartSlot(trendGrid, 'crash-rate', { onError: onChartError });
  const energy = new ChartSlot(trendGrid, 'energy', { onError: onChartError });
  const locationChart = new ChartSlot(locGrid, 'crash-location', { onError: onChartError });
  // A sweep study's lines and heatmap, a sensitivity study's tornado charts (first).
  const sweep = mountSweep(figures, { id, ctx, onChartError, stem: () => `study-${id}`,
    onPointChange: () => { if (fullSummary) showSummary(fullSummary); } });
  // Outside `figures`: a sensitivity study's document does not wait for a summary.
  const tornadoHost = h('div', { class: 'tornado-host' });
  waiting.before(tornadoHost);
  const tornado = mountTornado(tornadoHost, { id, ctx, onChartError, stem: () => `study-${id}` });
  const byCar = new Map();
  const hists = new Map();
  const ssmCharts = new Map();
  let ssmCar = null;
  let ssmMpr = null;

  let study = null;
  let summary = null; // what the MPR figures draw: a sweep study's points at one sweep point
  let fullSummary = null; // the server's document (downloads, the sweep section)
  let histMprs = []; // the defaults near 0.2/0.5/0.8 until the user picks
  let histChosen = false;
  let locMpr = null;

  const stem = () => `study-${id}`;
  jsonBtn.addEventListener('click', () => download(`${stem()}-summary.json`,
    new Blob([JSON.stringify(fullSummary, null, 2)], { type: 'application/json' })));
  csvBtn.addEventListener('click', () => download(`${stem()}-summary.csv`,
    new Blob([summaryCsv(fullSummary)], { type: 'text/csv' })));
  cancelBtn.addEventListener('click', async () => {
    cancelBtn.disabled = true;
    try { await cancelStudy(id); } catch (e) { ctx.reportError(e, 'Could not cancel the study'); }
    cancelBtn.disabled = false;
  });
  locSelect.addEventListener('change', () => { locMpr = Number(locSelect.value); drawLocation(); });
  ssmMprSelect.addEventListener('change', () => { ssmMpr = Number(ssmMprSelect.value); drawSsm(); });
  ssmMeasureSelect.addEventListener('change', () => drawSsm());

  function showStudy(s) {
    study = s;
    const name = s.name || `Study #${s.id}`;
    title.textContent = name;
    ctx.setTitle(name);
    clear(meta);
    const item = (k, v) => meta.append(h('div', {}, h('dt', {}, k), h('dd', {}, v)));
    item('id', String(s.id));
    item('status', s.status);
    item('owner', s.owner || '—');
    item('algorithms', (s.algorithms || []).join(', '));
    item('MPR', (s.mpr || []).map(formatMpr).join(', '));
    item('seed', s.seed === undefined || s.seed === null ? '—' : String(s.seed));
    item('created', formatTime(s.created));
    item('finished', formatTime(s.finished));
    setProgress(pb, progressOf(s), progressLabel(s));
    stateLine.textContent = isActive(s) ? `The study is ${s.status}; the figures fill in as results arrive.` : `The study is ${s.status}.`;
    cancelBtn.hidden = !isActive(s);
    clear(problems);
    if (s.error) problems.append(errorBox(new Error(String(s.error)), 'The study reported an error'));
  }

  function drawByCar() {
    const algs = algorithmsOf(summary);
    for (const [alg, slot] of byCar) if (!algs.includes(alg)) { slot.destroy(); byCar.delete(alg); }
    for (const alg of algs) {
      if (!byCar.has(alg)) {
        const slot = new ChartSlot(byCarGrid, `crash-by-car-${alg}`, { onError: onChartError });
        slot.fileStem = `${stem()}-${alg}-crashes-by-car`;
        byCar.set(alg, slot);
      }
      byCar.get(alg).update(crashByCarSpec(summary, alg));
    }
  }

  function drawHistograms() {
    const mprs = mprsOf(summary);
    if (!histChosen) histMprs = defaultMprChoices(mprs);
    clear(histChoices).append(h('legend', {}, 'MPRs shown'));
    for (const m of mprs) {
      const cid = `hist-mpr-${formatMpr(m)}`;
      const box = h('input', { type: 'checkbox', id: cid, checked: histMprs.some((x) => sameMpr(x, m)) });
      box.addEventListener('change', () => {
        histChosen = true;
        histMprs = box.checked ? [...histMprs, m].sort((a, b) => a - b) : histMprs.filter((x) => !sameMpr(x, m));
        drawHistograms();
      });
      histChoices.append(h('span', { class: 'check' }, box, h('label', { for: cid }, formatMpr(m))));
    }
    const want = histMprs.filter((m) => mprs.some((x) => sameMpr(x, m)));
    const keys = want.map(formatMpr);
    for (const [k, slot] of hists) if (!keys.includes(k)) { slot.destroy(); hists.delete(k); }
    for (const m of want) {
      const k = formatMpr(m);
      if (!hists.has(k)) {
        const slot = new ChartSlot(histGrid, `energy-histogram-${k}`, { onError: onChartError });
        slot.fileStem = `${stem()}-energy-per-crash-mpr-${k}`;
        hists.set(k, slot);
      }
    }
    // Keep the charts in MPR order.
    for (const k of [...hists.keys()].sort((a, b) => Number(a) - Number(b))) histGrid.append(hists.get(k).figure);
    for (const m of want) hists.get(formatMpr(m)).update(histogramSpec(summary, m), { emptyText: 'No crashes at this MPR.' });
  }

  function drawLocation() {
    const mprs = mprsOf(summary);
    if (locMpr === null || !mprs.some((m) => sameMpr(m, locMpr))) {
      const d = defaultMprChoices(mprs, [0.5]);
      locMpr = d.length ? d[0] : null;
    }
    const current = [...locSelect.options].map((o) => o.value).join(',');
    if (current !== mprs.map(formatMpr).join(',')) {
      clear(locSelect);
      for (const m of mprs) locSelect.append(h('option', { value: formatMpr(m) }, formatMpr(m)));
    }
    if (locMpr === null) return;
    locSelect.value = formatMpr(locMpr);
    locationChart.fileStem = `${stem()}-crash-location-mpr-${formatMpr(locMpr)}`;
    locationChart.update(crashLocationSpec(summary, locMpr));
  }

  function drawSsm() {
    const old = unrecordedPoints(summary);
    ssmNote.hidden = !old.length;
    ssmNote.textContent = old.length
      ? `${old.length} of ${(summary.points || []).length} points were stored before the surrogate safety measures existed: `
        + 'their columns are empty (null) and they are left out here.'
      : '';
    const any = hasSsm(summary);
    ssmSection.hidden = !any && !old.length;
    if (!any) return;
    for (const m of SSM_MEASURES) {
      if (!ssmCharts.has(m.key)) {
        const slot = new ChartSlot(ssmGrid, `ssm-${m.key}`, { onError: onChartError });
        slot.fileStem = `${stem()}-${m.key}`;
        ssmCharts.set(m.key, slot);
      }
      ssmCharts.get(m.key).update(ssmSpec(summary, m.key), { emptyText: 'No values (no crash, or not recorded).' });
    }
    const mprs = mprsOf(summary);
    if (ssmMpr === null || !mprs.some((m) => sameMpr(m, ssmMpr))) {
      const d = defaultMprChoices(mprs, [0]);
      ssmMpr = d.length ? d[0] : null;
    }
    const current = [...ssmMprSelect.options].map((o) => o.value).join(',');
    if (current !== mprs.map(formatMpr).join(',')) {
      clear(ssmMprSelect);
      for (const m of mprs) ssmMprSelect.append(h('option', { value: formatMpr(m) }, formatMpr(m)));
    }
    if (ssmMpr === null) return;
    ssmMprSelect.value = formatMpr(ssmMpr);
    if (!ssmCar) ssmCar = new ChartSlot(ssmCarGrid, 'ssm-by-car', { onError: onChartError });
    const key = ssmMeasureSelect.value;
    ssmCar.fileStem = `${stem()}-${key}-by-car-mpr-${formatMpr(ssmMpr)}`;
    ssmCar.update(ssmByCarSpec(summary, ssmMpr, key), { emptyText: 'No recorded crash at this MPR.' });
  }

  function drawTables() {
    const t = summaryTable(summary);
    const table = h('table', { class: 'data numbers' },
      h('caption', { class: 'visually-hidden' }, 'Every number of the summary, one row per algorithm and MPR'),
      h('thead', {}, h('tr', {}, t.header.map((c) => h('th', { scope: 'col' }, c)))),
      h('tbody', {}, t.rows.map((r) => h('tr', {}, r.map((v, i) => h(i < 1 ? 'th' : 'td', i < 1 ? { scope: 'row' } : {},
        i === 1 ? formatMpr(v) : formatNumber(v)))))));
    tableWrap.replaceChildren(table);
    const config = summary.config || (study && study.config) || {};
    const rows = flattenConfig(config);
    const ptable = h('table', { class: 'data params' },
      h('caption', { class: 'visually-hidden' }, 'Resolved model parameters'),
      h('thead', {}, h('tr', {}, h('th', { scope: 'col' }, 'parameter'), h('th', { scope: 'col' }, 'value'))),
      h('tbody', {}, rows.map(([k, v]) => h('tr', {}, h('th', { scope: 'row' }, k), h('td', {}, configValueText(v))))));
    paramWrap.replaceChildren(ptable);
    paramSummary.textContent = `Resolved parameters (${rows.length}, seed ${summary.seed ?? (study && study.seed) ?? '—'})`;
  }

  function showSummary(full) {
    fullSummary = full;
    // A sweep study's MPR figures are those of one sweep point (chosen in its section).
    const s = sweep.update(full, { kind: study && study.kind });
    summary = s;
    waiting.hidden = true;
    figures.hidden = false;
    jsonBtn.disabled = false;
    csvBtn.disabled = false;
    crashRate.fileStem = `${stem()}-crash-rate`;
    energy.fileStem = `${stem()}-energy-loss`;
    crashRate.update(crashRateSpec(s));
    energy.update(energySpec(s));
    drawByCar();
    drawHistograms();
    drawLocation();
    drawSsm();
    drawTables();
    figures.dataset.partial = s.partial ? 'true' : 'false';
    const n = (s.points || []).length;
    if (s.partial) stateLine.textContent = `${stateLine.textContent} Partial results: ${n} ${n === 1 ? 'point' : 'points'} so far.`;
  }

  let lastError = '';
  const reportOnce = (e, prefix) => {
    const key = `${prefix}:${e.message}`;
    if (key === lastError) return;
    lastError = key;
    clear(problems).append(errorBox(e, prefix));
  };

  let finalDone = false;
  const stop = poller(async () => {
    if (finalDone) return;
    let s;
    try {
      const r = await getStudy(id);
      s = r.data;
      if (r.changed || !study) showStudy(s);
      await tornado.poll(s);
    } catch (e) {
      reportOnce(e, 'Could not load the study');
      if (e instanceof ApiError && e.status === 404) { finalDone = true; waiting.hidden = true; pb.wrap.hidden = true; }
      return;
    }
    try {
      const r = await getSummary(id);
      if (r.changed || !fullSummary) showSummary(r.data);
      lastError = '';
    } catch (e) {
      // Before the first chunk is stored there may be no summary yet.
      if (!(isActive(s) && e instanceof ApiError && (e.status === 404 || e.status === 409))) reportOnce(e, 'Could not load the summary');
    }
    if (!isActive(s)) {
      finalDone = true;
      if (!summary) waiting.textContent = 'This study has no results.';
    }
  }, 1000);

  return () => {
    stop();
    for (const slot of [crashRate, energy, locationChart, ...byCar.values(), ...hists.values(), ...ssmCharts.values()]) slot.destroy();
    ssmCar?.destroy();
    sweep.destroy();
    tornado.destroy();
  };
}

