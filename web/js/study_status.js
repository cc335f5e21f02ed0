// A study resource's status and progress (GET /api/v1/studies[/{id}]) as the views
// show them: active or not, progress in %, the row of the studies table.

import { formatMpr } from './format.js';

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
