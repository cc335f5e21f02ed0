// The study view's sweep figures (a study with "sweep", docs/api.md): a measure
// over the first swept parameter, one line per algorithm with its CI band, at
// an MPR chosen here (a 2-D sweep: at the chosen value of the second); a 2-D
// sweep also as a heatmap of one algorithm, and its "difference to the baseline
// point" mode: the paired differences of GET .../differences (one request for
// every cell) to the cell picked as the baseline.

import { getDifferences } from '../api.js';
import { formatMpr, formatNumber, sameMpr } from '../format.js';
import { algorithmsOf, mprsOf, defaultMprChoices } from '../summary.js';
import { sweepKeysOf, sweepValuesOf, availableMeasures, sweepMeasure, pointName, pointAt } from '../sweep.js';
import { sweepLinesSpec, heatmapSpec, differenceHeatmapSpec } from '../specs/sweep.js';
import { ChartSlot } from '../charts.js';
import { h, clear } from '../dom.js';

// Keeps a <select>'s options equal to `items` ([value, text]) and its value.
function fill(select, items, value) {
  const want = items.map(([v]) => String(v)).join('\n');
  if ([...select.options].map((o) => o.value).join('\n') !== want) {
    clear(select);
    for (const [v, text] of items) select.append(h('option', { value: String(v) }, text));
  }
  if (value !== undefined && value !== null) select.value = String(value);
}

export function mountSweep(parent, { id, ctx, onChartError, stem, onPointChange = () => {} }) {
  const section = h('section', { class: 'figure-group', id: 'fig-sweep', hidden: true }, h('h3', {}, 'Sweep'));
  const intro = h('p', { class: 'status', id: 'sweep-intro' });
  const measureSel = h('select', { id: 'sweep-measure' });
  const mprSel = h('select', { id: 'sweep-mpr' });
  const ySel = h('select', { id: 'sweep-y-value' });
  const yLabel = h('label', { for: 'sweep-y-value' });
  const yWrap = h('span', { class: 'inline-choices', hidden: true }, yLabel, ySel);
  const controls = h('div', { class: 'inline-choices' },
    h('label', { for: 'sweep-measure' }, 'Measure'), measureSel, h('label', { for: 'sweep-mpr' }, 'MPR'), mprSel, yWrap);
  const linesGrid = h('div', { class: 'chart-grid wide' });

  const heatBox = h('div', { id: 'sweep-heatmap-box', hidden: true });
  const algSel = h('select', { id: 'sweep-algorithm' });
  const diffBox = h('input', { type: 'checkbox', id: 'sweep-diff' });
  const bxSel = h('select', { id: 'sweep-baseline-x' });
  const bySel = h('select', { id: 'sweep-baseline-y' });
  const bxLabel = h('label', { for: 'sweep-baseline-x' });
  const byLabel = h('label', { for: 'sweep-baseline-y' });
  const baselineWrap = h('span', { class: 'inline-choices', hidden: true }, 'baseline:', bxLabel, bxSel, byLabel, bySel);
  const diffNote = h('p', { class: 'status', id: 'sweep-diff-note', 'aria-live': 'polite' });
  const heatGrid = h('div', { class: 'chart-grid wide' });
  heatBox.append(h('h4', {}, 'Heatmap over both swept parameters'),
    h('div', { class: 'inline-choices' }, h('label', { for: 'sweep-algorithm' }, 'Algorithm'), algSel,
      h('span', { class: 'check' }, diffBox, h('label', { for: 'sweep-diff' }, 'Difference to the baseline point (paired)')),
      baselineWrap),
    diffNote, heatGrid);
  // The sweep point of the MPR figures below the section.
  const atBox = h('div', { class: 'inline-choices', id: 'sweep-at' });
  let at = {};
  section.append(intro, controls, linesGrid, heatBox, atBox);
  parent.prepend(section);

  // The chart slots exist once there is something to draw (a study without a
  // sweep has none: every figure of the page renders).
  let linesSlot = null;
  let heatSlot = null;
  const lines = () => linesSlot || (linesSlot = new ChartSlot(linesGrid, 'sweep-lines', { onError: onChartError }));
  const heat = () => heatSlot || (heatSlot = new ChartSlot(heatGrid, 'sweep-heatmap', { onError: onChartError }));
  let summary = null;
  let state = { measure: 'crash_rate', mpr: null, y: null, algorithm: null, bx: null, by: null };
  let diffKey = '';
  let diffDoc = null;
  let alive = true;

  const read = () => {
    state = { measure: measureSel.value, mpr: Number(mprSel.value), y: ySel.value === '' ? null : Number(ySel.value),
      algorithm: algSel.value, bx: bxSel.value === '' ? null : Number(bxSel.value), by: bySel.value === '' ? null : Number(bySel.value) };
    draw();
  };
  for (const el of [measureSel, mprSel, ySel, algSel, bxSel, bySel, diffBox]) el.addEventListener('change', read);

  function drawDifferences(keys) {
    const info = sweepMeasure(state.measure);
    if (!info.pairedMetric) {
      diffNote.textContent = `The server pairs the crash rate, P(any crash) and the energy losses; ${info.label} has no paired difference, so its values are shown.`;
      return false;
    }
    const [xKey, yKey] = keys;
    const baseline = pointName(state.algorithm, state.mpr, { [xKey]: state.bx, [yKey]: state.by });
    // A new request when the baseline, the measure or the summary (a running study) changed.
    const key = `${baseline}|${info.pairedMetric}|${summary.points.map((p) => p.iterations).join(',')}`;
    const opts = { algorithm: state.algorithm, mpr: state.mpr, xKey, yKey, measureKey: state.measure, baseline: { x: state.bx, y: state.by } };
    if (key === diffKey && diffDoc) {
      heat().update(differenceHeatmapSpec(diffDoc, opts));
      return true;
    }
    diffKey = key;
    diffDoc = null;
    diffNote.textContent = `Loading the paired differences to ${baseline}…`;
    getDifferences(id, { baseline, metric: info.pairedMetric, algorithm: state.algorithm, mpr: formatMpr(state.mpr) }).then(({ data }) => {
      if (!alive || diffKey !== key) return;
      diffDoc = data;
      diffNote.textContent = `${info.label} of each cell − the baseline ${baseline}, paired by iteration (the same platoons); the 95 % interval, its width and p on hover.`;
      heat().update(differenceHeatmapSpec(data, opts));
    }).catch((e) => {
      if (!alive || diffKey !== key) return;
      diffKey = '';
      diffNote.textContent = '';
      ctx.reportError(e, 'Could not load the paired differences');
    });
    return true;
  }

  function drawAt(s, keys) {
    const next = {};
    for (const k of keys) {
      const vs = sweepValuesOf(s, k);
      next[k] = at[k] !== undefined && vs.some((v) => sameMpr(v, at[k])) ? at[k] : vs[0];
    }
    at = next;
    const want = keys.join('\n');
    if (atBox.dataset.keys !== want) {
      atBox.dataset.keys = want;
      clear(atBox).append(h('span', {}, 'The figures vs MPR below are at'));
      keys.forEach((k, i) => {
        const sel = h('select', { id: `sweep-at-${i}`, 'data-key': k });
        sel.addEventListener('change', () => { at = { ...at, [k]: Number(sel.value) }; onPointChange(); });
        atBox.append(h('label', { for: `sweep-at-${i}` }, `${k} =`), sel);
      });
    }
    keys.forEach((k, i) => fill(atBox.querySelector(`#sweep-at-${i}`), sweepValuesOf(s, k).map((v) => [v, formatNumber(v)]), at[k]));
  }

  function draw() {
    if (!summary) return;
    const keys = sweepKeysOf(summary);
    const mprs = mprsOf(summary);
    const measures = availableMeasures(summary);
    if (!measures.some((m) => m.key === state.measure)) state.measure = 'crash_rate';
    fill(measureSel, measures.map((m) => [m.key, m.label]), state.measure);
    if (state.mpr === null || !mprs.some((m) => sameMpr(m, state.mpr))) state.mpr = defaultMprChoices(mprs, [0.5])[0];
    fill(mprSel, mprs.map((m) => [formatMpr(m), formatMpr(m)]), formatMpr(state.mpr));
    const [xKey, yKey] = keys;
    const fixed = {};
    if (yKey) {
      const ys = sweepValuesOf(summary, yKey);
      if (state.y === null || !ys.some((v) => sameMpr(v, state.y))) state.y = ys[0];
      yLabel.textContent = `${yKey} =`;
      fill(ySel, ys.map((v) => [v, formatNumber(v)]), state.y);
      fixed[yKey] = state.y;
    }
    yWrap.hidden = !yKey;
    lines().fileStem = `${stem()}-sweep-${state.measure}-mpr-${formatMpr(state.mpr)}`;
    lines().update(sweepLinesSpec(summary, state.measure, { key: xKey, mpr: state.mpr, fixed }));

    heatBox.hidden = !yKey;
    if (!yKey) return;
    const algs = algorithmsOf(summary);
    if (!algs.includes(state.algorithm)) state.algorithm = algs[0];
    fill(algSel, algs.map((a) => [a, a]), state.algorithm);
    const xs = sweepValuesOf(summary, xKey);
    const ys = sweepValuesOf(summary, yKey);
    if (state.bx === null || !xs.some((v) => sameMpr(v, state.bx))) state.bx = xs[0];
    if (state.by === null || !ys.some((v) => sameMpr(v, state.by))) state.by = ys[0];
    bxLabel.textContent = `${xKey} =`;
    byLabel.textContent = `${yKey} =`;
    fill(bxSel, xs.map((v) => [v, formatNumber(v)]), state.bx);
    fill(bySel, ys.map((v) => [v, formatNumber(v)]), state.by);
    baselineWrap.hidden = !diffBox.checked;
    heat().fileStem = `${stem()}-heatmap-${state.algorithm}-${state.measure}${diffBox.checked ? '-difference' : ''}-mpr-${formatMpr(state.mpr)}`;
    heat().figure.dataset.mode = diffBox.checked ? 'difference' : 'value';
    if (diffBox.checked && drawDifferences(keys)) return;
    if (!diffBox.checked) diffNote.textContent = '';
    heat().update(heatmapSpec(summary, state.measure, { algorithm: state.algorithm, mpr: state.mpr, xKey, yKey }));
  }

  return {
    section,
    // `kind`: the study's; a sensitivity study's one-at-a-time "sweep" is its
    // tornado's (views/tornado_section.js), not a grid to draw here.
    // Returns the summary the MPR figures draw: `s` itself, or for a sweep
    // study its points at the sweep point chosen in `#sweep-at`.
    update(s, { kind } = {}) {
      const keys = sweepKeysOf(s);
      const grid = kind !== 'sensitivity' && keys.length >= 1 && keys.length <= 2;
      section.hidden = !grid;
      if (!keys.length) return s;
      drawAt(s, keys);
      const filtered = { ...s, points: (s.points || []).filter((p) => pointAt(p, { fixed: at })) };
      if (!grid) return filtered;
      summary = s;
      const n = new Set(s.points.map((p) => JSON.stringify(p.sweep))).size;
      intro.textContent = `${n} sweep points over ${keys.join(' × ')}, every algorithm and MPR; iteration j is the same platoon at every point wherever the swept parameter does not change the draws (docs/model.md, "Sweeps").`;
      draw();
      return filtered;
    },
    destroy() { alive = false; linesSlot?.destroy(); heatSlot?.destroy(); section.remove(); },
  };
}
