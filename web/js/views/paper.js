// View "Paper" (#/studies/{id}/paper): the paper's claims checked on a successful
// study (GET /claims, computed once by the server when the study finished) and the
// paper's figures drawn from its summary (specs/paper.js, the list report.html draws
// too). While the study runs, or for the moment before its claims are stored, the
// view polls and says what it waits for.

import { getStudy, getSummary, getClaims, ApiError } from '../api.js';
import { studyHash } from '../routes.js';
import { isActive } from '../study_status.js';
import { claimsTable, verdictSummary } from '../claims.js';
import { paperFigures } from '../specs/paper.js';
import { ChartSlot, download } from '../charts.js';
import { h, clear, errorBox, poller } from '../dom.js';

const GROUPS = [
  ['by-car', 'Crashes at each car position, by MPR (Figs. 2–5)'],
  ['trends', 'Crash rate and energy loss vs MPR (Figs. 6–7)'],
  ['histograms', 'Energy loss per crash at MPR 0.2, 0.5, 0.8 (Figs. 8–10)'],
  ['location', 'Crash location by algorithm at MPR 0.2, 0.5, 0.8 (Figs. 11–13)'],
];

const badge = (verdict, label) => h('span', { class: `verdict verdict-${verdict}` }, label);

function claimsTableElement(table) {
  const verdictCell = (r) => (r.readings.length
    ? h('td', { class: 'verdicts-cell' }, r.readings.map((x) => h('div', { dataset: { reading: x.key } }, badge(x.verdict, x.label), ` ${x.name}`)))
    : h('td', { class: 'verdicts-cell' }, badge(r.verdict, r.label)));
  return h('table', { class: 'data claims' },
    h('caption', { class: 'visually-hidden' }, 'The paper\'s claims, one row per claim, with the verdict on this study\'s records'),
    h('thead', {}, h('tr', {}, ['#', 'claim (the paper\'s words)', 'section', 'verdict', 'our numbers, 95 % CIs'].map((c) => h('th', { scope: 'col' }, c)))),
    h('tbody', {}, table.rows.map((r) => h('tr', { dataset: { claim: r.id, verdict: r.verdict } },
      h('th', { scope: 'row' }, r.id),
      h('td', { class: 'claim-text' }, r.text, r.paper ? h('div', { class: 'muted' }, `“${r.paper}”`) : null),
      h('td', {}, r.source),
      verdictCell(r),
      h('td', { class: 'evidence' }, r.summary ? h('div', {}, r.summary) : null,
        r.numbers.length ? h('ul', {}, r.numbers.map((line) => h('li', {}, line))) : null)))));
}

export function render(root, route, ctx) {
  const id = route.id;
  ctx.setTitle(`Study ${id}: the paper`);
  const title = h('h2', {}, `Study #${id}: the paper's claims`);
  const back = h('a', { class: 'button', href: studyHash(id) }, 'Back to the study');
  const jsonBtn = h('button', { type: 'button', disabled: true }, 'Download claims (JSON)');
  const stateLine = h('p', { class: 'status', id: 'paper-status', 'aria-live': 'polite' }, 'Loading the study…');
  const problems = h('div', { class: 'problems' });
  const claimsSection = h('section', { class: 'figure-group', id: 'claims' }, h('h3', {}, 'Claims'));
  const verdicts = h('p', { class: 'verdicts' });
  const claimsWrap = h('div', { class: 'table-wrap' });
  claimsSection.append(verdicts, claimsWrap);
  claimsSection.hidden = true;
  const figures = h('section', { class: 'figures', id: 'paper-figures', 'aria-label': 'The paper\'s figures' });
  const grids = new Map();
  for (const [group, heading] of GROUPS) {
    const grid = h('div', { class: group === 'location' ? 'chart-grid wide' : 'chart-grid' });
    grids.set(group, grid);
    figures.append(h('section', { class: 'figure-group', id: `paper-${group}` }, h('h3', {}, heading), grid));
  }
  figures.hidden = true;
  root.append(title, stateLine, h('div', { class: 'actions' }, back, jsonBtn), problems, claimsSection, figures);

  const onChartError = (e) => ctx.reportError(e, 'A chart failed to render');
  const slots = new Map();
  let claims = null;
  jsonBtn.addEventListener('click', () => download(`study-${id}-claims.json`,
    new Blob([JSON.stringify(claims, null, 2)], { type: 'application/json' })));

  function drawFigures(summary) {
    const list = paperFigures(summary);
    for (const f of list) {
      if (!slots.has(f.name)) {
        const slot = new ChartSlot(grids.get(f.group), f.name, { onError: onChartError });
        slot.fileStem = `study-${id}-${f.name}`;
        slots.set(f.name, slot);
      }
      slots.get(f.name).update(f.spec, { emptyText: f.emptyText });
    }
    figures.hidden = list.length === 0;
  }

  function showClaims(doc) {
    claims = doc;
    const table = claimsTable(doc);
    verdicts.textContent = `${table.rows.length} claims: ${verdictSummary(table.counts) || 'none'}.`;
    claimsWrap.replaceChildren(claimsTableElement(table));
    claimsSection.hidden = false;
    jsonBtn.disabled = false;
  }

  let done = false;
  let haveSummary = false;
  const stop = poller(async () => {
    if (done) return;
    let study;
    try {
      study = (await getStudy(id)).data;
    } catch (e) {
      clear(problems).append(errorBox(e, 'Could not load the study'));
      if (e instanceof ApiError && e.status === 404) { done = true; stateLine.textContent = ''; }
      return;
    }
    if (study.name) { title.textContent = `${study.name}: the paper's claims`; ctx.setTitle(`${study.name}: the paper`); }
    if (isActive(study)) {
      stateLine.textContent = `The study is ${study.status}; its claims are checked once it is successful.`;
      return;
    }
    if (study.status !== 'successful') {
      done = true;
      stateLine.textContent = `The study is ${study.status}: claims are checked only on a successful study.`;
      return;
    }
    try {
      if (!haveSummary) { drawFigures((await getSummary(id)).data); haveSummary = true; }
      const r = await getClaims(id);
      showClaims(r.data);
      stateLine.textContent = 'Claims checked on this study\'s per-iteration records when it finished.';
      clear(problems);
      done = true;
    } catch (e) {
      if (e instanceof ApiError && e.status === 503) {
        stateLine.textContent = 'The study is successful; its claims are being checked…';
        return;
      }
      clear(problems).append(errorBox(e, 'Could not load the claims'));
      done = true;
    }
  }, 1000);

  return () => {
    stop();
    for (const slot of slots.values()) slot.destroy();
  };
}
