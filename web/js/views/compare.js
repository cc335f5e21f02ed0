// View "Compare" (#/compare?ids=a,b,...): two or more studies on the same axes —
// crash rate with CI bands, energy loss, crash location at one MPR, the
// surrogate safety measures overlaid (summary/2) — and the parameters in which
// they differ.

import { listStudies, getStudy, getSummary } from '../api.js';
import { formatMpr, sameMpr } from '../format.js';
import { compareHash, studyHash } from '../routes.js';
import { mprsOf, defaultMprChoices } from '../summary.js';
import { studyLabels, configDifferences } from '../comparison.js';
import { compareCrashRateSpec, compareEnergySpec, compareLocationSpec, compareSsmSpec, compareSsmByCarSpec } from '../specs/compare.js';
import { SSM_MEASURES, SSM_CRASH_MEASURES, hasSsm } from '../specs/ssm.js';
import { ChartSlot } from '../charts.js';
import { h, clear, errorBox } from '../dom.js';
import { mountPointCompare } from './compare_points.js';

export function render(root, route, ctx) {
  ctx.setTitle('Compare studies');
  const ids = route.ids || [];
  root.append(h('h2', {}, 'Compare studies'));
  let alive = true;
  const slots = [];

  // Picker: the ids in the URL plus a list of recent studies to tick.
  const picker = h('form', { class: 'picker', id: 'compare-picker' });
  const idInput = h('input', { id: 'compare-ids', type: 'text', value: ids.join(','), autocomplete: 'off' });
  const list = h('div', { class: 'compare-list' }, h('p', { class: 'status' }, 'Loading recent studies…'));
  picker.append(h('label', { for: 'compare-ids' }, 'Study ids (comma-separated)'), idInput,
    h('button', { type: 'submit', class: 'primary' }, 'Compare'), list);
  picker.addEventListener('submit', (ev) => {
    ev.preventDefault();
    const chosen = idInput.value.split(',').map((s) => s.trim()).filter(Boolean);
    location.hash = compareHash(chosen);
  });
  const pickerBox = h('details', { class: 'advanced', open: ids.length < 2 }, h('summary', {}, 'Choose studies'), picker);
  root.append(pickerBox);

  listStudies({ limit: 50 }).then(({ data: page }) => {
    if (!alive) return;
    clear(list);
    const studies = page.studies || [];
    if (!studies.length) { list.append(h('p', {}, 'No studies yet.')); return; }
    for (const s of studies) {
      const cid = `cmp-${s.id}`;
      const box = h('input', { type: 'checkbox', id: cid, value: String(s.id), checked: ids.includes(String(s.id)) });
      box.addEventListener('change', () => {
        const cur = idInput.value.split(',').map((x) => x.trim()).filter(Boolean);
        const next = box.checked ? [...new Set([...cur, String(s.id)])] : cur.filter((x) => x !== String(s.id));
        idInput.value = next.join(',');
      });
      list.append(h('div', { class: 'check' }, box, h('label', { for: cid },
        `#${s.id} ${s.name || ''} — ${s.status}, ${(s.algorithms || []).join(', ')}`)));
    }
  }).catch((e) => { if (alive) clear(list).append(errorBox(e, 'Could not list the studies')); });

  if (ids.length < 2) {
    root.append(h('p', {}, 'Pick two or more studies (for example the same study with one parameter changed), '
      + 'or one study to compare two of its points.'));
    // One study: two of its points (sweep values included), paired by the server.
    if (ids.length === 1) mountPointCompare(root, { id: ids[0], query: route.query || {}, ctx, alive: () => alive });
    return () => { alive = false; };
  }

  const status = h('div', { class: 'status', 'aria-live': 'polite' }, `Loading ${ids.length} studies…`);
  root.append(status);
  Promise.all(ids.map(async (id) => {
    const study = (await getStudy(id)).data;
    const summary = (await getSummary(id)).data;
    return { ...study, summary };
  })).then((studies) => {
    if (!alive) return;
    clear(status);
    const labels = studyLabels(studies);
    const entries = studies.map((s, i) => ({ label: labels[i], summary: s.summary }));
    const partial = labels.filter((_, i) => studies[i].summary.partial);
    if (partial.length) status.append(h('p', {}, `Still running (partial results): ${partial.join(', ')}.`));

    root.append(h('ul', { class: 'compare-legend' }, studies.map((s, i) => h('li', {},
      h('a', { href: studyHash(s.id) }, labels[i]), ` — #${s.id}, ${s.status}, seed ${s.seed ?? s.summary.seed ?? '—'}`))));

    const grid = h('div', { class: 'chart-grid' });
    root.append(grid);
    const onError = (e) => ctx.reportError(e, 'A chart failed to render');
    const rate = new ChartSlot(grid, 'compare-crash-rate', { onError });
    rate.fileStem = `compare-${ids.join('-')}-crash-rate`;
    const energy = new ChartSlot(grid, 'compare-energy', { onError });
    energy.fileStem = `compare-${ids.join('-')}-energy-loss`;
    slots.push(rate, energy);
    rate.update(compareCrashRateSpec(entries));
    energy.update(compareEnergySpec(entries));

    const mprs = [];
    for (const e of entries) for (const m of mprsOf(e.summary)) if (!mprs.some((x) => sameMpr(x, m))) mprs.push(m);
    mprs.sort((a, b) => a - b);
    if (mprs.length) {
      const sel = h('select', { id: 'compare-mpr' }, mprs.map((m) => h('option', { value: formatMpr(m) }, formatMpr(m))));
      sel.value = formatMpr(defaultMprChoices(mprs, [0.5])[0]);
      const locGrid = h('div', { class: 'chart-grid wide' });
      root.append(h('div', { class: 'inline-choices' }, h('label', { for: 'compare-mpr' }, 'Crash location at MPR'), sel), locGrid);
      const loc = new ChartSlot(locGrid, 'compare-crash-location', { onError });
      slots.push(loc);
      const draw = () => {
        loc.fileStem = `compare-${ids.join('-')}-crash-location-mpr-${sel.value}`;
        loc.update(compareLocationSpec(entries, Number(sel.value)));
      };
      sel.addEventListener('change', draw);
      draw();
    }

    // The surrogate safety measures, the studies overlaid (those stored before
    // the measures existed have none and draw nothing).
    if (entries.some((e) => hasSsm(e.summary))) {
      const without = labels.filter((_, i) => !hasSsm(entries[i].summary));
      root.append(h('h3', {}, 'Surrogate safety measures'));
      if (without.length) {
        root.append(h('p', { class: 'status', id: 'compare-ssm-note' },
          `Not recorded (stored before the measures existed): ${without.join(', ')}.`));
      }
      const ssmGrid = h('div', { class: 'chart-grid' });
      root.append(ssmGrid);
      for (const m of SSM_MEASURES) {
        const slot = new ChartSlot(ssmGrid, `compare-ssm-${m.key}`, { onError });
        slot.fileStem = `compare-${ids.join('-')}-${m.key}`;
        slots.push(slot);
        slot.update(compareSsmSpec(entries, m.key), { emptyText: 'No values.' });
      }
      if (mprs.length) {
        const msel = h('select', { id: 'compare-ssm-measure' }, SSM_CRASH_MEASURES.map((m) => h('option', { value: m.key }, m.label)));
        const psel = h('select', { id: 'compare-ssm-mpr' }, mprs.map((m) => h('option', { value: formatMpr(m) }, formatMpr(m))));
        psel.value = formatMpr(defaultMprChoices(mprs, [0])[0]);
        const carGrid = h('div', { class: 'chart-grid wide' });
        root.append(h('div', { class: 'inline-choices' }, h('label', { for: 'compare-ssm-measure' }, 'By car position:'), msel,
          h('label', { for: 'compare-ssm-mpr' }, 'MPR'), psel), carGrid);
        const car = new ChartSlot(carGrid, 'compare-ssm-by-car', { onError });
        slots.push(car);
        const drawCar = () => {
          car.fileStem = `compare-${ids.join('-')}-${msel.value}-by-car-mpr-${psel.value}`;
          car.update(compareSsmByCarSpec(entries, Number(psel.value), msel.value), { emptyText: 'No recorded crash at this MPR.' });
        };
        msel.addEventListener('change', drawCar);
        psel.addEventListener('change', drawCar);
        drawCar();
      }
    }

    const diffs = configDifferences(studies);
    root.append(h('h3', {}, 'Parameters that differ'));
    if (!diffs.length) root.append(h('p', {}, 'The resolved parameters and seeds are identical.'));
    else {
      root.append(h('div', { class: 'table-wrap' }, h('table', { class: 'data' },
        h('thead', {}, h('tr', {}, h('th', { scope: 'col' }, 'parameter'), labels.map((l) => h('th', { scope: 'col' }, l)))),
        h('tbody', {}, diffs.map((d) => h('tr', {}, h('th', { scope: 'row' }, d.key), d.values.map((v) => h('td', {}, v))))))));
    }
  }).catch((e) => {
    if (!alive) return;
    clear(status).append(errorBox(e, 'Could not load the studies to compare'));
  });

  return () => { alive = false; for (const s of slots) s.destroy(); };
}
