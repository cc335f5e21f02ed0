// The new-study form (views/new_study.js) without the DOM: MPR text, form values
// -> POST body, the server's error fields -> form controls, parameter groups and hints.

// "Reproduce the paper": its experiment design (Section 4), as form values. The paper
// ran 1000 iterations per MPR (100 for TKED, for its cost); a study has one iteration
// count for every point, so TKED gets 1000 as well: more, never fewer, than the paper.
// Its algorithms are the catalogue's rows marked `paper` (GET /api/v1/algorithms):
// paperPreset(catalogue) fills them in.
export const PAPER_PRESET = Object.freeze({
  name: 'Reproduce the paper',
  mpr: '0:1:0.1',
  iterations: '1000',
});

// The catalogue's algorithms (GET /api/v1/algorithms) in the form's order: the
// paper's four first, then the literature's baselines, each in the catalogue's order.
export function orderAlgorithms(algorithms = []) {
  return [...algorithms.filter((a) => a.paper), ...algorithms.filter((a) => !a.paper)];
}

// The paper preset with the paper's algorithms from the catalogue.
export function paperPreset(algorithms = []) {
  return { ...PAPER_PRESET, algorithms: algorithms.filter((a) => a.paper).map((a) => a.name) };
}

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
