// Pure functions between the API's JSON and what the views show: Vega-Lite specs,
// table rows, CSV, routes, form values. No DOM, no fetch: unit-tested under node.
// The summary document is `platoonlab.summary/1` (docs/summary.md); cars are numbered
// as in the paper: car 1 is the lead, a crash "at car i" is the pair (i-1, i).

// Okabe & Ito's colour-blind-safe palette, yellow last (weak on white).
export const OKABE_ITO = ['#0072B2', '#D55E00', '#009E73', '#CC79A7', '#E69F00', '#56B4E9', '#000000', '#F0E442'];
export const TYPE_COLORS = { leader: '#000000', HV: '#D55E00', ICV: '#0072B2' };
const VL_SCHEMA = 'https://vega.github.io/schema/vega-lite/v6.json';

// ---------- formatting ----------

// MPR values arrive as binary floats (0.30000000000000004); show them as typed.
export function formatMpr(m) {
  if (m === null || m === undefined || Number.isNaN(Number(m))) return '';
  return String(Number(Number(m).toFixed(6)));
}

export function formatNumber(x, digits = 4) {
  if (x === null || x === undefined) return '—';
  if (typeof x !== 'number') return String(x);
  if (!Number.isFinite(x)) return String(x);
  if (Number.isInteger(x)) return String(x);
  const a = Math.abs(x);
  if (a !== 0 && (a < 1e-3 || a >= 1e6)) return Number(x.toPrecision(digits)).toExponential();
  return String(Number(x.toPrecision(digits)));
}

export function sameMpr(a, b) {
  return Math.abs(Number(a) - Number(b)) < 1e-9;
}

// ---------- routes ----------

// '#/studies/7' -> {name:'study', id:'7', query:{}}; unknown -> {name:'notfound'}.
export function parseRoute(hash) {
  let h = String(hash || '').replace(/^#/, '');
  if (h === '' || h === '/') return { name: 'studies', query: {} };
  const qi = h.indexOf('?');
  const path = qi >= 0 ? h.slice(0, qi) : h;
  const query = {};
  if (qi >= 0) for (const [k, v] of new URLSearchParams(h.slice(qi + 1))) query[k] = v;
  const parts = path.split('/').filter(Boolean).map((p) => { try { return decodeURIComponent(p); } catch { return p; } });
  if (parts.length === 1 && parts[0] === 'new') return { name: 'new', query };
  if (parts.length === 1 && parts[0] === 'studies') return { name: 'studies', query };
  if (parts.length === 2 && parts[0] === 'studies') return { name: 'study', id: parts[1], query };
  if (parts.length === 1 && parts[0] === 'compare') {
    const ids = (query.ids || '').split(',').map((s) => s.trim()).filter(Boolean);
    return { name: 'compare', ids, query };
  }
  if (parts.length === 2 && parts[0] === 'replay') return { name: 'replay', id: parts[1], query };
  return { name: 'notfound', path, query };
}

export function studyHash(id) { return `#/studies/${encodeURIComponent(id)}`; }
export function compareHash(ids) { return `#/compare?ids=${ids.map(encodeURIComponent).join(',')}`; }
export function replayHash(id, { algorithm, mpr, iteration } = {}) {
  const q = new URLSearchParams();
  if (algorithm) q.set('algorithm', algorithm);
  if (mpr !== undefined && mpr !== null && mpr !== '') q.set('mpr', formatMpr(mpr));
  if (iteration !== undefined && iteration !== null && iteration !== '') q.set('iteration', String(iteration));
  const s = q.toString();
  return `#/replay/${encodeURIComponent(id)}${s ? `?${s}` : ''}`;
}

// ---------- new-study form ----------

// "0:1:0.1" or "0, 0.5, 1" -> the API's mpr value; throws Error with a message.
export function parseMprText(text) {
  const t = String(text || '').trim();
  if (t === '') throw new Error('enter a range from:to:step or a list such as 0, 0.5, 1');
  if (t.includes(':')) {
    const p = t.split(':').map((s) => s.trim());
    if (p.length !== 3 || p.some((s) => s === '' || !Number.isFinite(Number(s)))) {
      throw new Error(`"${t}" is not from:to:step (three numbers)`);
    }
    return { from: Number(p[0]), to: Number(p[1]), step: Number(p[2]) };
  }
  const list = t.split(/[\s,;]+/).filter(Boolean);
  const nums = list.map(Number);
  const bad = list.find((s, i) => !Number.isFinite(nums[i]));
  if (bad !== undefined) throw new Error(`"${bad}" is not a number`);
  return nums;
}

// Form values (strings) -> POST body. Only parameters that differ from the default
// are sent, so the stored study shows what the user changed.
export function buildStudyRequest(form, parameters = []) {
  const body = { algorithms: [...form.algorithms] };
  if (form.name && form.name.trim()) body.name = form.name.trim();
  body.mpr = parseMprText(form.mpr);
  body.iterations = form.iterations === '' ? NaN : Number(form.iterations);
  if (form.seed !== undefined && String(form.seed).trim() !== '') body.seed = Number(form.seed);
  const params = {};
  const byKey = new Map(parameters.map((p) => [p.key, p]));
  for (const [key, raw] of Object.entries(form.params || {})) {
    const s = String(raw).trim();
    if (s === '') continue;
    const p = byKey.get(key);
    let value = s;
    if (!p || p.kind !== 'choice') {
      const n = Number(s);
      value = Number.isFinite(n) ? n : s; // a non-number goes through: the server names it
    }
    if (p && p.default !== undefined && value === p.default) continue;
    params[key] = value;
  }
  if (Object.keys(params).length) body.params = params;
  return body;
}

// The server's error field ("iterations", "mpr.step", "params.sd.time_headway_s",
// "algorithms[1]") -> the form control it belongs to, or null for the form itself.
export function fieldTarget(field, paramKeys = []) {
  if (!field) return null;
  const f = String(field).replace(/^\/+/, '').replace(/\//g, '.');
  const keys = new Set(paramKeys);
  const noPrefix = f.replace(/^params\./, '');
  if (keys.has(noPrefix)) return { kind: 'param', key: noPrefix };
  const head = f.split(/[.[]/)[0];
  if (['name', 'algorithms', 'mpr', 'iterations', 'seed'].includes(head)) return { kind: 'field', key: head };
  if (head === 'params') {
    // A dotted key with an index or sub-part ("params.hv.reaction_time_s.mean.x").
    const best = [...keys].filter((k) => noPrefix.startsWith(k)).sort((a, b) => b.length - a.length)[0];
    return best ? { kind: 'param', key: best } : null;
  }
  return null;
}

// Parameters grouped by the first part of their dotted key ("sd", "hv", "crash").
export function groupParameters(parameters = []) {
  const groups = new Map();
  for (const p of parameters) {
    const g = String(p.key).split('.')[0];
    if (!groups.has(g)) groups.set(g, []);
    groups.get(g).push(p);
  }
  return [...groups.entries()].map(([group, params]) => ({ group, params }));
}

export function parameterHint(p) {
  const parts = [];
  if (p.unit && p.unit !== '-') parts.push(`unit ${p.unit}`);
  if (p.default !== undefined) parts.push(`default ${Array.isArray(p.default) ? p.default.join(', ') : p.default}`);
  if (p.range) parts.push(p.kind === 'choice' ? p.range : `range ${p.range}`); // the server's own wording
  else if (p.kind === 'choice' && Array.isArray(p.choices)) parts.push(`one of ${p.choices.join(', ')}`);
  else if (p.min !== undefined || p.max !== undefined) {
    parts.push(`range ${p.min_exclusive ? '(' : '['}${p.min ?? '−∞'}, ${p.max ?? '∞'}${p.max_exclusive ? ')' : ']'}`);
  }
  return parts.join(' · ');
}

// ---------- study status ----------

export const ACTIVE_STATES = new Set(['accepted', 'running']);

export function isActive(study) { return !!study && ACTIVE_STATES.has(study.status); }

export function progressOf(study) {
  if (!study) return 0;
  let p = Number(study.progress);
  if (!Number.isFinite(p)) {
    const total = Number(study.iterations_total);
    p = total > 0 ? (100 * Number(study.iterations_done || 0)) / total : 0;
  }
  if (study.status === 'successful') p = 100;
  return Math.max(0, Math.min(100, p));
}

export function progressLabel(study) {
  const p = progressOf(study);
  const done = study && study.iterations_done;
  const total = study && study.iterations_total;
  const counts = Number.isFinite(done) && Number.isFinite(total) ? ` (${done} / ${total} iterations)` : '';
  return `${Math.floor(p)} %${counts}`;
}

export function studyRow(study) {
  return {
    id: String(study.id),
    name: study.name || `study ${study.id}`,
    owner: study.owner || '—',
    status: study.status,
    progress: progressOf(study),
    progressText: progressLabel(study),
    created: study.created || '',
    algorithms: (study.algorithms || []).join(', '),
    mpr: (study.mpr || []).map(formatMpr).join(', '),
    cancellable: isActive(study),
  };
}

// ---------- summary helpers ----------

export function algorithmsOf(summary) {
  const seen = [];
  for (const p of (summary && summary.points) || []) if (!seen.includes(p.algorithm)) seen.push(p.algorithm);
  return seen;
}

export function mprsOf(summary) {
  const out = [];
  for (const p of (summary && summary.points) || []) if (!out.some((m) => sameMpr(m, p.mpr))) out.push(p.mpr);
  return out.sort((a, b) => a - b);
}

// The study's MPRs nearest the paper's typical ones (0.2, 0.5, 0.8), without repeats.
export function defaultMprChoices(mprs, targets = [0.2, 0.5, 0.8]) {
  const out = [];
  if (!mprs.length) return out;
  for (const t of targets) {
    const best = mprs.reduce((b, m) => (Math.abs(m - t) < Math.abs(b - t) ? m : b), mprs[0]);
    if (!out.some((m) => sameMpr(m, best))) out.push(best);
  }
  return out.sort((a, b) => a - b);
}

function ci(arr, i) { return Array.isArray(arr) && arr[i] !== undefined ? arr[i] : null; }

const baseConfig = {
  background: null,
  font: 'system-ui, sans-serif',
  range: { category: OKABE_ITO },
  axis: { labelFontSize: 11, titleFontSize: 12 },
  legend: { labelFontSize: 11, titleFontSize: 12, labelLimit: 280 },
  view: { stroke: '#ccc' },
};

function base(title, description) {
  return {
    $schema: VL_SCHEMA,
    title,
    description,
    width: 'container',
    height: 260,
    autosize: { type: 'fit-x', contains: 'padding' },
    config: baseConfig,
  };
}

// (a) crash probability at each car position, one line per MPR (paper Figs. 2–5, top).
export function crashByCarRows(summary, algorithm) {
  const rows = [];
  for (const p of (summary && summary.points) || []) {
    if (p.algorithm !== algorithm) continue;
    for (const c of p.by_car || []) {
      rows.push({
        car: c.car, mpr: formatMpr(p.mpr), mpr_value: p.mpr, crashes: c.crashes,
        probability: c.probability, lo: ci(c.ci95, 0), hi: ci(c.ci95, 1),
      });
    }
  }
  return rows;
}

export function crashByCarSpec(summary, algorithm) {
  const rows = crashByCarRows(summary, algorithm);
  const order = mprsOf({ points: (summary.points || []).filter((p) => p.algorithm === algorithm) }).map(formatMpr);
  return {
    ...base(`${algorithm}: crash probability by car position`,
      `Crash probability at each car (car i = crash between car i-1 and car i) for ${algorithm}, one line per MPR`),
    data: { values: rows },
    mark: { type: 'line', point: true, strokeWidth: 1.5 },
    encoding: {
      x: { field: 'car', type: 'ordinal', title: 'car (crash with its predecessor)', axis: { labelAngle: 0 } },
      y: { field: 'probability', type: 'quantitative', title: 'crash probability per iteration' },
      color: { field: 'mpr', type: 'ordinal', title: 'MPR', sort: order, scale: { scheme: 'viridis' } },
      tooltip: [
        { field: 'mpr', title: 'MPR' }, { field: 'car' }, { field: 'crashes' },
        { field: 'probability', format: '.4f' }, { field: 'lo', title: 'CI95 low', format: '.4f' },
        { field: 'hi', title: 'CI95 high', format: '.4f' },
      ],
    },
  };
}

// Series of one metric vs MPR; `series` names the line ("SD", or "study 3 · SD").
export function metricRows(summary, metric, seriesOf = (p) => p.algorithm) {
  const rows = [];
  for (const p of (summary && summary.points) || []) {
    const r = { series: seriesOf(p), algorithm: p.algorithm, mpr: p.mpr, iterations: p.iterations };
    if (metric === 'crash_rate') {
      r.value = p.crash_rate; r.lo = ci(p.crash_rate_ci95, 0); r.hi = ci(p.crash_rate_ci95, 1);
    } else if (metric === 'energy') {
      r.value = p.mean_energy_loss_per_iteration_kj;
    } else if (metric === 'energy_per_crash') {
      r.value = p.energy_loss_per_crash_kj ? p.energy_loss_per_crash_kj.mean : null;
    } else if (metric === 'any_crash') {
      r.value = p.any_crash_probability;
    }
    rows.push(r);
  }
  return rows.sort((a, b) => (a.series < b.series ? -1 : a.series > b.series ? 1 : a.mpr - b.mpr));
}

// (b) crash rate vs MPR with the 95 % CI as a band, one line per series (Fig. 6).
// In a comparison (rows carry `study`) colour names the algorithm and the line style
// (dash, point shape, bar shade) names the study, so "one parameter changed" reads at a glance.
function seriesStyle(rows) {
  const compared = rows.some((r) => r.study !== undefined);
  const studies = [...new Set(rows.map((r) => r.study))];
  return {
    compared,
    color: { field: compared ? 'algorithm' : 'series', type: 'nominal', title: 'algorithm' },
    dash: compared ? { strokeDash: { field: 'study', type: 'nominal', title: 'study', sort: studies } } : {},
    shape: compared ? { shape: { field: 'study', type: 'nominal', title: 'study', sort: studies } } : {},
    detail: compared ? { detail: { field: 'series', type: 'nominal' } } : {},
    shade: compared ? { opacity: { field: 'study', type: 'ordinal', title: 'study', sort: studies, scale: { range: [1, 0.45] } } } : {},
    tip: compared ? [{ field: 'study' }, { field: 'algorithm' }] : [{ field: 'series', title: 'algorithm' }],
  };
}

export function crashRateSpecFromRows(rows, title = 'Average crash rate vs MPR') {
  const x = { field: 'mpr', type: 'quantitative', title: 'MPR (share of ICVs among followers)', scale: { domain: [0, 1] } };
  const st = seriesStyle(rows);
  const { color } = st;
  return {
    ...base(title, 'Average crash rate (recorded crashes per follower and iteration) vs MPR, 95 % confidence band'),
    data: { values: rows.filter((r) => r.value !== null && r.value !== undefined) },
    layer: [
      {
        mark: { type: 'area', opacity: 0.2 },
        transform: [{ filter: 'datum.lo !== null && datum.hi !== null' }],
        encoding: { x, y: { field: 'lo', type: 'quantitative', title: 'crash rate' }, y2: { field: 'hi' }, color, ...st.detail },
      },
      {
        mark: { type: 'line', point: true },
        encoding: {
          x, y: { field: 'value', type: 'quantitative', title: 'crash rate' }, color, ...st.dash, ...st.shape,
          tooltip: [...st.tip, { field: 'mpr', title: 'MPR' },
            { field: 'value', title: 'crash rate', format: '.5f' }, { field: 'lo', title: 'CI95 low', format: '.5f' },
            { field: 'hi', title: 'CI95 high', format: '.5f' }],
        },
      },
    ],
  };
}

export function crashRateSpec(summary) {
  return crashRateSpecFromRows(metricRows(summary, 'crash_rate'));
}

// (c) mean energy loss per iteration vs MPR (the paper's "total energy loss", Fig. 7).
export function energySpecFromRows(rows, title = 'Energy loss vs MPR') {
  const st = seriesStyle(rows);
  return {
    ...base(title, 'Mean kinetic-energy loss per iteration (kJ) vs MPR, one line per algorithm'),
    data: { values: rows.filter((r) => r.value !== null && r.value !== undefined) },
    mark: { type: 'line', point: true },
    encoding: {
      x: { field: 'mpr', type: 'quantitative', title: 'MPR (share of ICVs among followers)', scale: { domain: [0, 1] } },
      y: { field: 'value', type: 'quantitative', title: 'mean energy loss per iteration (kJ)' },
      color: st.color, ...st.dash, ...st.shape,
      tooltip: [...st.tip, { field: 'mpr', title: 'MPR' },
        { field: 'value', title: 'kJ per iteration', format: '.3f' }],
    },
  };
}

export function energySpec(summary) {
  return energySpecFromRows(metricRows(summary, 'energy'));
}

// (d) histogram of energy loss per crash at one MPR, algorithms side by side (Figs. 8–10).
// Bins after the last non-empty one (of any algorithm at this MPR) are left out: the
// study's shared edges reach the worst crash of any point, most bins stay empty.
export function histogramRows(summary, mpr) {
  const rows = [];
  const here = ((summary && summary.points) || []).filter((p) => sameMpr(p.mpr, mpr) && p.energy_histogram);
  let lastBin = 0;
  for (const p of here) (p.energy_histogram.counts || []).forEach((c, i) => { if (c > 0 && i > lastBin) lastBin = i; });
  for (const p of here) {
    const { edges_kj: edges = [], counts = [] } = p.energy_histogram;
    const total = counts.reduce((s, c) => s + (c || 0), 0);
    counts.forEach((c, i) => {
      if (edges[i] === undefined || edges[i + 1] === undefined || i > lastBin) return;
      rows.push({
        algorithm: p.algorithm, bin: i, lo: edges[i], hi: edges[i + 1],
        label: `${formatNumber(edges[i], 3)}–${formatNumber(edges[i + 1], 3)}`,
        count: c, share: total > 0 ? c / total : 0,
      });
    });
  }
  return rows;
}

export function histogramSpec(summary, mpr) {
  const rows = histogramRows(summary, mpr);
  const labels = [];
  for (const r of [...rows].sort((a, b) => a.bin - b.bin)) if (!labels.includes(r.label)) labels.push(r.label);
  return {
    ...base(`Energy loss per crash at MPR ${formatMpr(mpr)}`,
      `Histogram of kinetic-energy loss per recorded crash at MPR ${formatMpr(mpr)}, algorithms side by side`),
    data: { values: rows },
    mark: { type: 'bar' },
    encoding: {
      x: { field: 'label', type: 'ordinal', sort: labels, title: 'energy loss per crash (kJ)', axis: { labelAngle: -45 } },
      xOffset: { field: 'algorithm', type: 'nominal' },
      y: { field: 'count', type: 'quantitative', title: 'crashes' },
      color: { field: 'algorithm', type: 'nominal', title: 'algorithm' },
      tooltip: [{ field: 'algorithm' }, { field: 'label', title: 'kJ' }, { field: 'count', title: 'crashes' },
        { field: 'share', title: 'share of crashes', format: '.1%' }],
    },
  };
}

// (e) crash location in the platoon by algorithm at one MPR, with Wilson CIs (Figs. 11–13).
export function crashLocationRows(summary, mpr, seriesOf = (p) => p.algorithm) {
  const rows = [];
  for (const p of (summary && summary.points) || []) {
    if (!sameMpr(p.mpr, mpr)) continue;
    for (const c of p.by_car || []) {
      rows.push({ series: seriesOf(p), algorithm: p.algorithm, car: c.car, crashes: c.crashes,
        probability: c.probability, lo: ci(c.ci95, 0), hi: ci(c.ci95, 1) });
    }
  }
  return rows;
}

export function crashLocationSpecFromRows(rows, mpr, title) {
  const x = { field: 'car', type: 'ordinal', title: 'car (crash with its predecessor)', axis: { labelAngle: 0 } };
  const xOffset = { field: 'series', type: 'nominal' };
  const st = seriesStyle(rows);
  const { color } = st;
  return {
    ...base(title || `Crash location in the platoon at MPR ${formatMpr(mpr)}`,
      `Crash probability at each car position at MPR ${formatMpr(mpr)}, by algorithm, with Wilson 95 % intervals`),
    data: { values: rows },
    layer: [
      {
        mark: { type: 'bar' },
        encoding: {
          x, xOffset, color, ...st.shade, y: { field: 'probability', type: 'quantitative', title: 'crash probability per iteration' },
          tooltip: [...st.tip, { field: 'car' }, { field: 'crashes' },
            { field: 'probability', format: '.4f' }, { field: 'lo', title: 'CI95 low', format: '.4f' },
            { field: 'hi', title: 'CI95 high', format: '.4f' }],
        },
      },
      {
        mark: { type: 'rule', color: '#333' },
        transform: [{ filter: 'datum.lo !== null && datum.hi !== null' }],
        encoding: { x, xOffset, y: { field: 'lo', type: 'quantitative' }, y2: { field: 'hi' } },
      },
    ],
  };
}

export function crashLocationSpec(summary, mpr) {
  return crashLocationSpecFromRows(crashLocationRows(summary, mpr), mpr);
}

// ---------- tables and downloads ----------

export function carNumbers(summary) {
  const cars = new Set();
  for (const p of (summary && summary.points) || []) for (const c of p.by_car || []) cars.add(c.car);
  return [...cars].sort((a, b) => a - b);
}

// One row per (algorithm, MPR) point with every scalar of the summary.
export function summaryColumns(summary) {
  const cols = [
    ['algorithm', (p) => p.algorithm],
    ['mpr', (p) => p.mpr],
    ['iterations', (p) => p.iterations],
    ['crashes', (p) => p.crashes ?? null],
    ['crash_rate', (p) => p.crash_rate],
    ['crash_rate_ci95_lo', (p) => ci(p.crash_rate_ci95, 0)],
    ['crash_rate_ci95_hi', (p) => ci(p.crash_rate_ci95, 1)],
    ['any_crash_probability', (p) => p.any_crash_probability],
    ['mean_crashes_per_iteration', (p) => p.mean_crashes_per_iteration],
    ['energy_loss_per_crash_kj_mean', (p) => p.energy_loss_per_crash_kj?.mean ?? null],
    ['energy_loss_per_crash_kj_median', (p) => p.energy_loss_per_crash_kj?.median ?? null],
    ['energy_loss_per_crash_kj_p95', (p) => p.energy_loss_per_crash_kj?.p95 ?? null],
    ['mean_energy_loss_per_iteration_kj', (p) => p.mean_energy_loss_per_iteration_kj],
    ['min_gap_m_mean', (p) => p.min_gap_m?.mean ?? null],
    ['min_gap_m_p5', (p) => p.min_gap_m?.p5 ?? null],
    ['min_ttc_s_median', (p) => p.min_ttc_s?.median ?? null],
    ['min_ttc_s_p5', (p) => p.min_ttc_s?.p5 ?? null],
  ];
  for (const car of carNumbers(summary)) {
    const get = (p) => (p.by_car || []).find((c) => c.car === car);
    cols.push([`car${car}_crashes`, (p) => get(p)?.crashes ?? null]);
    cols.push([`car${car}_probability`, (p) => get(p)?.probability ?? null]);
    cols.push([`car${car}_ci95_lo`, (p) => ci(get(p)?.ci95, 0)]);
    cols.push([`car${car}_ci95_hi`, (p) => ci(get(p)?.ci95, 1)]);
  }
  return cols;
}

export function summaryTable(summary) {
  const cols = summaryColumns(summary);
  const points = [...((summary && summary.points) || [])];
  return {
    header: cols.map(([name]) => name),
    rows: points.map((p) => cols.map(([, get]) => {
      const v = get(p);
      return v === undefined ? null : v;
    })),
  };
}

function csvCell(v) {
  if (v === null || v === undefined) return '';
  const s = typeof v === 'number' ? String(v) : String(v);
  return /[",\n\r]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
}

export function toCsv(header, rows) {
  return [header, ...rows].map((r) => r.map(csvCell).join(',')).join('\r\n') + '\r\n';
}

export function summaryCsv(summary) {
  const t = summaryTable(summary);
  return toCsv(t.header, t.rows);
}

// Nested config -> [[dotted key, value]], sorted by key.
export function flattenConfig(obj, prefix = '', out = []) {
  if (obj === null || typeof obj !== 'object' || Array.isArray(obj)) {
    out.push([prefix, obj]);
    return out;
  }
  const keys = Object.keys(obj).sort();
  if (!keys.length && prefix) out.push([prefix, {}]);
  for (const k of keys) flattenConfig(obj[k], prefix ? `${prefix}.${k}` : k, out);
  return prefix ? out : out.sort((a, b) => (a[0] < b[0] ? -1 : a[0] > b[0] ? 1 : 0));
}

export function configValueText(v) {
  if (v === null || v === undefined) return '—';
  if (typeof v === 'object') return JSON.stringify(v);
  return String(v);
}

// ---------- compare ----------

// Label of a study in a comparison: its name, made unique with the id when needed.
export function studyLabels(studies) {
  const names = studies.map((s) => s.name || `study ${s.id}`);
  return studies.map((s, i) => (names.filter((n) => n === names[i]).length > 1 ? `${names[i]} (#${s.id})` : names[i]));
}

// Keys of the resolved config (and seed) whose values differ between the studies.
export function configDifferences(studies) {
  const flat = studies.map((s) => new Map(flattenConfig({ seed: s.seed ?? s.summary?.seed, ...(s.config || s.summary?.config || {}) })));
  const keys = new Set();
  for (const m of flat) for (const k of m.keys()) keys.add(k);
  const diffs = [];
  for (const k of [...keys].sort()) {
    const vals = flat.map((m) => (m.has(k) ? configValueText(m.get(k)) : '—'));
    if (new Set(vals).size > 1) diffs.push({ key: k, values: vals });
  }
  return diffs;
}

// [{label, summary}] -> one summary-like object whose series are "label · algorithm".
export function compareRows(entries, metric) {
  const rows = [];
  for (const { label, summary } of entries) {
    rows.push(...metricRows(summary, metric, (p) => `${label} · ${p.algorithm}`).map((r) => ({ ...r, study: label })));
  }
  return rows;
}

export function compareCrashRateSpec(entries) {
  return crashRateSpecFromRows(compareRows(entries, 'crash_rate'), 'Average crash rate vs MPR (compared)');
}

export function compareEnergySpec(entries) {
  return energySpecFromRows(compareRows(entries, 'energy'), 'Energy loss vs MPR (compared)');
}

export function compareLocationSpec(entries, mpr) {
  const rows = [];
  for (const { label, summary } of entries) {
    rows.push(...crashLocationRows(summary, mpr, (p) => `${label} · ${p.algorithm}`).map((r) => ({ ...r, study: label })));
  }
  return crashLocationSpecFromRows(rows, mpr, `Crash location at MPR ${formatMpr(mpr)} (compared)`);
}

// ---------- replay ----------

export function trajectoryRows(traj) {
  const types = new Map((traj.cars || []).map((c) => [c.car, c.type]));
  return (traj.samples || []).map((s) => ({
    t: s.t, car: s.car, type: s.type || types.get(s.car) || 'HV', x: s.x, v: s.v, a: s.a,
    carLabel: `car ${s.car} (${s.type || types.get(s.car) || 'HV'})`,
  }));
}

export function crashMarks(traj) {
  // Place each crash on the striking car's own trace at the crash time.
  const bySample = new Map();
  for (const s of traj.samples || []) bySample.set(`${s.car}@${Math.round(s.t * 1000)}`, s);
  const dt = traj.dt_s || 0.1;
  return (traj.crashes || []).map((c) => {
    const t = c.time_s ?? c.t;
    const k = Math.round(t / dt) * dt;
    const s = bySample.get(`${c.car}@${Math.round(k * 1000)}`) || bySample.get(`${c.car}@${Math.round(t * 1000)}`);
    return { car: c.car, t, x: s ? s.x : null, v: s ? s.v : null,
      impact_speed: c.impact_speed_mps ?? c.impact_speed ?? null,
      energy: c.energy_loss_j ?? c.energy_loss ?? null };
  }).filter((m) => m.x !== null);
}

const typeScale = { domain: ['leader', 'HV', 'ICV'], range: [TYPE_COLORS.leader, TYPE_COLORS.HV, TYPE_COLORS.ICV] };
const dashScale = { domain: ['leader', 'HV', 'ICV'], range: [[1, 0], [6, 3], [1, 0]] };

function replayTitle(traj) {
  return `${traj.algorithm} · MPR ${formatMpr(traj.mpr)} · iteration ${traj.iteration}`;
}

export function spaceTimeSpec(traj) {
  const rows = trajectoryRows(traj);
  const crashes = crashMarks(traj);
  return {
    ...base(`Space–time diagram: ${replayTitle(traj)}`,
      'Position of every car over time, one line per car; HV dashed, ICV solid; crashes marked with crosses'),
    height: 320,
    layer: [
      {
        data: { values: rows },
        mark: { type: 'line', strokeWidth: 1.5 },
        encoding: {
          x: { field: 't', type: 'quantitative', title: 'time (s)', axis: { tickCount: 10 } },
          y: { field: 'x', type: 'quantitative', title: 'position (m)', scale: { zero: false } },
          detail: { field: 'car', type: 'nominal' },
          color: { field: 'type', type: 'nominal', title: 'car type', scale: typeScale },
          strokeDash: { field: 'type', type: 'nominal', title: 'car type', scale: dashScale },
          tooltip: [{ field: 'carLabel', title: 'car' }, { field: 't', title: 't (s)' }, { field: 'x', title: 'x (m)', format: '.2f' }],
        },
      },
      {
        data: { values: crashes },
        mark: { type: 'point', shape: 'cross', size: 200, filled: true, color: '#000000', stroke: '#ffffff', strokeWidth: 0.5 },
        encoding: {
          x: { field: 't', type: 'quantitative' },
          y: { field: 'x', type: 'quantitative' },
          tooltip: [{ field: 'car', title: 'crash at car' }, { field: 't', title: 't (s)', format: '.1f' },
            { field: 'impact_speed', title: 'impact speed (m/s)', format: '.2f' }],
        },
      },
    ],
  };
}

export function speedSpec(traj) {
  const rows = trajectoryRows(traj);
  return {
    ...base(`Speed profiles: ${replayTitle(traj)}`, 'Speed of every car over time, one line per car; HV dashed, ICV solid'),
    data: { values: rows },
    mark: { type: 'line', strokeWidth: 1.2 },
    encoding: {
      x: { field: 't', type: 'quantitative', title: 'time (s)', axis: { tickCount: 10 } },
      y: { field: 'v', type: 'quantitative', title: 'speed (m/s)' },
      detail: { field: 'car', type: 'nominal' },
      color: { field: 'type', type: 'nominal', title: 'car type', scale: typeScale },
      strokeDash: { field: 'type', type: 'nominal', title: 'car type', scale: dashScale },
      tooltip: [{ field: 'carLabel', title: 'car' }, { field: 't', title: 't (s)' }, { field: 'v', title: 'v (m/s)', format: '.2f' }],
    },
  };
}

// A file name safe on every OS: "study-3-crash-rate.svg".
export function slug(s) {
  return String(s).toLowerCase().replace(/[^a-z0-9.]+/g, '-').replace(/^-+|-+$/g, '').slice(0, 80) || 'chart';
}
