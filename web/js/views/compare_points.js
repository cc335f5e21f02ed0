// The compare view with one study (#/compare?ids=7[&a=SD@0.5@k=v&b=...&metric=]):
// two of its points — algorithm, MPR and every swept value — compared by the
// server, paired by iteration (GET .../compare): the difference a − b, its
// 95 % interval, p and n. The chosen points are kept in the URL.

import { getStudy, getSummary, getCompare } from '../api.js';
import { formatMpr, formatNumber, sameMpr } from '../format.js';
import { studyHash } from '../routes.js';
import { algorithmsOf, mprsOf } from '../summary.js';
import { sweepKeysOf, sweepValuesOf, pointName, parsePointName } from '../sweep.js';
import { h, clear, errorBox } from '../dom.js';

const METRICS = [
  ['crash_rate', 'crash rate'], ['any_crash_probability', 'P(any crash)'],
  ['mean_crashes_per_iteration', 'crashes per iteration'],
  ['mean_energy_loss_per_iteration_kj', 'energy loss per iteration (kJ)'],
  ['energy_loss_per_crash_kj', 'energy loss per crash (kJ)'],
];

function pointPicker(name, summary, initial) {
  const keys = sweepKeysOf(summary);
  const fields = h('fieldset', { class: 'inline-choices', id: `point-${name}` }, h('legend', {}, `Point ${name}`));
  const sel = (sid, label, items, value) => {
    const s = h('select', { id: sid, 'data-role': label }, items.map(([v, t]) => h('option', { value: String(v) }, t)));
    if (value !== undefined) {
      const match = items.find(([v]) => (typeof v === 'number' ? sameMpr(v, value) : v === value));
      if (match) s.value = String(match[0]);
    }
    fields.append(h('label', { for: sid }, label), s);
    return s;
  };
  const alg = sel(`point-${name}-algorithm`, 'algorithm', algorithmsOf(summary).map((a) => [a, a]), initial && initial.algorithm);
  const mpr = sel(`point-${name}-mpr`, 'MPR', mprsOf(summary).map((m) => [m, formatMpr(m)]), initial && initial.mpr);
  const sweeps = keys.map((k, i) => [k, sel(`point-${name}-sweep-${i}`, k,
    sweepValuesOf(summary, k).map((v) => [v, formatNumber(v)]), initial && initial.sweep ? initial.sweep[k] : undefined)]);
  return {
    fields,
    value: () => pointName(alg.value, Number(mpr.value), Object.fromEntries(sweeps.map(([k, s]) => [k, Number(s.value)]))),
  };
}

export function mountPointCompare(root, { id, query, ctx, alive }) {
  const box = h('section', { class: 'figure-group', id: 'compare-points' }, h('h3', {}, `Two points of study #${id}`));
  const status = h('p', { class: 'status', 'aria-live': 'polite' }, 'Loading the study…');
  box.append(status);
  root.append(box);
  Promise.all([getStudy(id), getSummary(id)]).then(([{ data: study }, { data: summary }]) => {
    if (!alive()) return;
    clear(status).append('Pick two points of ', h('a', { href: studyHash(id) }, study.name || `study #${id}`),
      sweepKeysOf(summary).length ? ' (with their swept values)' : '',
      ': the server compares them on the same platoons (iteration j at both), a − b.');
    const points = summary.points || [];
    const first = points[0];
    const last = points[points.length - 1];
    const a = pointPicker('a', summary, parsePointName(query.a) || first);
    const b = pointPicker('b', summary, parsePointName(query.b) || last);
    const metric = h('select', { id: 'compare-metric' }, METRICS.map(([v, t]) => h('option', { value: v }, t)));
    if (METRICS.some(([v]) => v === query.metric)) metric.value = query.metric;
    const form = h('form', { id: 'compare-points-form', class: 'picker' }, a.fields, b.fields,
      h('div', { class: 'inline-choices' }, h('label', { for: 'compare-metric' }, 'metric'), metric),
      h('button', { type: 'submit', class: 'primary' }, 'Compare the points'));
    const result = h('div', { id: 'compare-points-result', 'aria-live': 'polite' });
    box.append(form, result);
    const run = async (pa, pb, m) => {
      clear(result).append(h('p', { class: 'status' }, `Comparing ${pa} with ${pb}…`));
      try {
        const { data } = await getCompare(id, { a: pa, b: pb, metric: m });
        if (!alive()) return;
        const ci = Array.isArray(data.ci95) ? `[${formatNumber(data.ci95[0])}, ${formatNumber(data.ci95[1])}]` : '—';
        const row = (k, v, key) => h('tr', {}, h('th', { scope: 'row' }, k), h('td', { 'data-field': key }, v));
        clear(result).append(h('table', { class: 'data', id: 'compare-points-table', dataset: { difference: String(data.difference) } },
          h('caption', {}, `${m}: a − b, paired by iteration`),
          h('tbody', {}, row('a', data.a, 'a'), row('b', data.b, 'b'), row('difference a − b', formatNumber(data.difference), 'difference'),
            row('95 % interval', ci, 'ci95'), row('p (two-sided)', formatNumber(data.p), 'p'), row('paired iterations n', String(data.n), 'n'))),
        ...(data.note ? [h('p', { class: 'status' }, data.note)] : []));
      } catch (e) {
        if (alive()) clear(result).append(errorBox(e, 'Could not compare the points'));
      }
    };
    form.addEventListener('submit', (ev) => {
      ev.preventDefault();
      const q = new URLSearchParams({ ids: String(id), a: a.value(), b: b.value(), metric: metric.value });
      const next = `#/compare?${q}`;
      if (location.hash === next) run(a.value(), b.value(), metric.value);
      else location.hash = next;
    });
    if (query.a && query.b) run(query.a, query.b, metric.value);
  }).catch((e) => { if (alive()) clear(status).append(errorBox(e, 'Could not load the study')); });
}
