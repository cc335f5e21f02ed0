// Reading the claims document `platoonlab.claims/1` (GET /api/v1/studies/{id}/claims,
// docs/api.md "Claims") for the Paper view's table: one row per claim with its
// verdict under each reading of the paper's "average crash rate" and its evidence as
// short text. Pure: no DOM.

import { formatNumber } from './format.js';

export const VERDICTS = ['pass', 'fail', 'partial', 'not_covered', 'info'];
const VERDICT_LABELS = { pass: 'pass', fail: 'fail', partial: 'partial', not_covered: 'not covered', info: 'info' };
// The two readings the summary carries (docs/summary.md), in the order shown.
export const READINGS = [
  ['crash_rate', 'crashes per follower'],
  ['any_crash_probability', 'platoons with a crash'],
];

export function verdictLabel(v) { return VERDICT_LABELS[v] || String(v ?? '—'); }

const knownVerdict = (v) => (VERDICTS.includes(v) ? v : 'not_covered');

function ciText(ci) {
  return Array.isArray(ci) && ci.length === 2 ? ` [${formatNumber(ci[0])}, ${formatNumber(ci[1])}]` : '';
}

// The numbers an evidence object holds, one line each: points ("SD@0 crash_rate
// 0.1115 [0.098, 0.12]") and paired comparisons ("DB@0.1 - DB@0 crash_rate +0.003
// [-0.004, 0.01], claimed > 0"), found at any depth; at most `limit` lines.
export function evidenceNumbers(evidence, limit = 8) {
  const lines = [];
  const visit = (v) => {
    if (!v || typeof v !== 'object') return;
    if (Array.isArray(v)) { v.forEach(visit); return; }
    if (typeof v.what === 'string' && typeof v.estimate === 'number') {
      const sign = v.estimate > 0 ? '+' : '';
      lines.push(`${v.what} ${v.metric || ''}: ${sign}${formatNumber(v.estimate)}${ciText(v.ci95_holm || v.ci95)}${v.claimed ? `, claimed ${v.claimed}` : ''}`);
      return;
    }
    if (typeof v.point === 'string' && (typeof v.value === 'number' || v.value === null)) {
      lines.push(`${v.point} ${v.metric || ''}: ${formatNumber(v.value)}${ciText(v.ci95)}`);
      return;
    }
    for (const x of Object.values(v)) visit(x);
  };
  visit(evidence);
  const seen = [...new Set(lines)];
  return seen.length > limit ? [...seen.slice(0, limit), `… ${seen.length - limit} more in the JSON`] : seen;
}

// {rows:[{id, text, paper, source, metric, verdict, label, readings:[{key, name,
// verdict, label}], summary, numbers:[lines]}], counts:{verdict: n}} — counts are of
// the claims' primary verdicts (the crash_rate reading).
export function claimsTable(doc) {
  const counts = Object.fromEntries(VERDICTS.map((v) => [v, 0]));
  const rows = [];
  for (const c of (doc && doc.claims) || []) {
    const verdict = knownVerdict(c.verdict);
    counts[verdict] += 1;
    const readings = [];
    if (c.readings && typeof c.readings === 'object') {
      for (const [key, name] of READINGS) {
        const r = c.readings[key];
        if (!r) continue;
        const v = knownVerdict(r.verdict);
        readings.push({ key, name, verdict: v, label: verdictLabel(v), summary: r.summary || (r.evidence && r.evidence.summary) || '' });
      }
    }
    const evidence = c.evidence || {};
    rows.push({
      id: c.id === undefined || c.id === null ? '' : String(c.id),
      text: c.text || '', paper: c.paper || '', source: c.source || '', metric: c.metric || '',
      verdict, label: verdictLabel(verdict), readings,
      summary: typeof evidence.summary === 'string' ? evidence.summary : '',
      numbers: evidenceNumbers(evidence),
    });
  }
  return { rows, counts };
}

// "3 pass, 1 fail, 10 not covered" (verdicts that occur, in VERDICTS order).
export function verdictSummary(counts) {
  return VERDICTS.filter((v) => counts[v] > 0).map((v) => `${counts[v]} ${verdictLabel(v)}`).join(', ');
}
