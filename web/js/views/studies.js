// View "Studies" (#/studies?status=&owner=): newest first, live progress bars while
// any study is active (conditional GETs, so an unchanged list costs a 304), cancel,
// pick several to compare.

import { listStudies, cancelStudy } from '../api.js';
import { studyRow, isActive } from '../study_status.js';
import { studyHash, compareHash } from '../routes.js';
import { h, clear, errorBox, formatTime, progressBar, setProgress, poller } from '../dom.js';

const STATUSES = ['', 'accepted', 'running', 'successful', 'failed', 'dismissed'];

export function render(root, route, ctx) {
  ctx.setTitle('Studies');
  const query = { status: route.query.status || '', owner: route.query.owner || '', limit: route.query.limit || '' };
  root.append(h('h2', {}, 'Studies'));

  const statusSel = h('select', { id: 'filter-status', name: 'status' },
    STATUSES.map((s) => h('option', { value: s, selected: s === query.status }, s || 'any')));
  const owner = h('input', { id: 'filter-owner', name: 'owner', type: 'text', value: query.owner, autocomplete: 'off' });
  const filters = h('form', { class: 'filters', role: 'search' },
    h('label', { for: 'filter-status' }, 'Status'), statusSel,
    h('label', { for: 'filter-owner' }, 'Owner'), owner,
    h('button', { type: 'submit' }, 'Filter'),
    h('a', { href: '#/new', class: 'button primary' }, 'New study'));
  filters.addEventListener('submit', (ev) => {
    ev.preventDefault();
    const q = new URLSearchParams();
    if (statusSel.value) q.set('status', statusSel.value);
    if (owner.value.trim()) q.set('owner', owner.value.trim());
    location.hash = `#/studies${q.toString() ? `?${q}` : ''}`;
  });
  root.append(filters);

  const message = h('div', { class: 'status', 'aria-live': 'polite' });
  const tbody = h('tbody');
  const table = h('table', { class: 'data studies' },
    h('caption', { class: 'visually-hidden' }, 'Studies, newest first'),
    h('thead', {}, h('tr', {}, ['Compare', 'Study', 'Status', 'Progress', 'Owner', 'Created', 'Algorithms', 'MPR', ''].map((t) => h('th', { scope: 'col' }, t)))),
    tbody);
  const compareBtn = h('button', { type: 'button', disabled: true }, 'Compare selected');
  const moreBtn = h('button', { type: 'button', hidden: true }, 'Load more');
  root.append(message, h('div', { class: 'table-wrap' }, table), h('div', { class: 'actions' }, compareBtn, moreBtn));

  const rows = new Map(); // id -> {tr, pb, statusCell, cancelBtn, checkbox}
  const selected = new Set();
  let pages = [studiesQuery(query)];
  let nextLink = null;
  let studies = [];

  const updateCompare = () => {
    compareBtn.disabled = selected.size < 2;
    compareBtn.textContent = `Compare selected (${selected.size})`;
  };
  compareBtn.addEventListener('click', () => { location.hash = compareHash([...selected]); });
  updateCompare();

  const rowFor = (s) => {
    const r = studyRow(s);
    let entry = rows.get(r.id);
    if (!entry) {
      const checkbox = h('input', { type: 'checkbox', 'aria-label': `Select ${r.name} for comparison` });
      checkbox.addEventListener('change', () => {
        if (checkbox.checked) selected.add(r.id); else selected.delete(r.id);
        updateCompare();
      });
      const pb = progressBar(r.progress, `Progress of ${r.name}`);
      const statusCell = h('td', { class: 'status-cell' });
      const cancelBtn = h('button', { type: 'button', class: 'small danger' }, 'Cancel');
      cancelBtn.addEventListener('click', async () => {
        cancelBtn.disabled = true;
        try { await cancelStudy(r.id); await refresh(); } catch (e) { ctx.reportError(e, `Could not cancel ${r.name}`); cancelBtn.disabled = false; }
      });
      const tr = h('tr', { dataset: { studyId: r.id } },
        h('td', {}, checkbox),
        h('td', {}, h('a', { href: studyHash(r.id) }, r.name), h('span', { class: 'muted' }, ` #${r.id}`)),
        statusCell,
        h('td', {}, pb.wrap),
        h('td', {}, r.owner),
        h('td', {}, formatTime(r.created)),
        h('td', {}, r.algorithms),
        h('td', { class: 'mpr-cell' }, r.mpr),
        h('td', {}, cancelBtn));
      entry = { tr, pb, statusCell, cancelBtn };
      rows.set(r.id, entry);
    }
    entry.statusCell.textContent = r.status;
    entry.statusCell.dataset.status = r.status;
    setProgress(entry.pb, r.progress, r.progressText);
    entry.cancelBtn.hidden = !r.cancellable;
    entry.cancelBtn.setAttribute('aria-label', `Cancel ${r.name}`);
    return entry.tr;
  };

  async function refresh() {
    const all = [];
    let next = null;
    for (const p of pages) {
      const { data: page } = await listStudies(p);
      all.push(...(page.studies || []));
      next = page.next || null;
    }
    studies = all;
    nextLink = next;
    moreBtn.hidden = !nextLink;
    const trs = studies.map(rowFor);
    const ids = new Set(studies.map((s) => String(s.id)));
    for (const id of [...rows.keys()]) if (!ids.has(id)) rows.delete(id);
    tbody.replaceChildren(...trs);
    clear(message);
    if (!studies.length) message.append(h('p', {}, 'No studies yet. ', h('a', { href: '#/new' }, 'Submit one.')));
  }

  moreBtn.addEventListener('click', async () => {
    if (!nextLink) return;
    pages = [...pages, nextLink];
    try { await refresh(); } catch (e) { pages.pop(); ctx.reportError(e, 'Could not load more studies'); }
  });

  let failed = false;
  const stop = poller(async () => {
    try {
      await refresh();
      failed = false;
    } catch (e) {
      if (!failed) { clear(message); message.append(errorBox(e, 'Could not load the studies')); }
      failed = true;
    }
  }, () => (studies.some(isActive) ? 1500 : 10000));
  // Fast while something runs; otherwise now and then, so other users' studies appear.
  return stop;
}

function studiesQuery(q) {
  const out = {};
  for (const [k, v] of Object.entries(q)) if (v) out[k] = v;
  return out;
}

