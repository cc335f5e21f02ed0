// View "Replay" (#/replay/{id}?algorithm=&mpr=&iteration=): one iteration recomputed
// by the server (/trajectory): a space–time diagram (one line per car, HV dashed,
// ICV solid, crashes marked) and the speed profiles.

import { getStudy, getTrajectory } from '../api.js';
import { formatMpr, formatNumber, sameMpr } from '../format.js';
import { replayHash, studyHash } from '../routes.js';
import { spaceTimeSpec, speedSpec } from '../specs/replay.js';
import { ChartSlot } from '../charts.js';
import { h, clear, errorBox } from '../dom.js';

export function render(root, route, ctx) {
  const id = route.id;
  ctx.setTitle(`Replay · study ${id}`);
  root.append(h('h2', {}, `Replay one iteration of study #${id}`),
    h('p', {}, h('a', { href: studyHash(id) }, 'Back to the study')));
  const status = h('div', { class: 'status', 'aria-live': 'polite' }, 'Loading the study…');
  root.append(status);
  let alive = true;
  const slots = [];

  getStudy(id).then(({ data: study }) => {
    if (!alive) return;
    clear(status);
    const algorithms = study.algorithms || [];
    const mprs = study.mpr || [];
    const perPoint = Number(study.iterations ?? study.config?.iterations ?? (study.iterations_total && algorithms.length && mprs.length
      ? study.iterations_total / (algorithms.length * mprs.length) : NaN));
    const q = route.query;
    const algorithm = algorithms.includes(q.algorithm) ? q.algorithm : algorithms[0];
    const mpr = q.mpr !== undefined && mprs.some((m) => sameMpr(m, Number(q.mpr))) ? Number(q.mpr) : mprs[0];
    const iteration = q.iteration !== undefined && q.iteration !== '' ? q.iteration : '0';

    const algSel = h('select', { id: 'replay-algorithm' }, algorithms.map((a) => h('option', { value: a, selected: a === algorithm }, a)));
    const mprSel = h('select', { id: 'replay-mpr' }, mprs.map((m) => h('option', { value: formatMpr(m), selected: sameMpr(m, mpr) }, formatMpr(m))));
    const itInput = h('input', { id: 'replay-iteration', type: 'number', min: '0', step: '1', value: iteration });
    if (Number.isFinite(perPoint)) itInput.max = String(perPoint - 1);
    const form = h('form', { class: 'filters', id: 'replay-form' },
      h('label', { for: 'replay-algorithm' }, 'Algorithm'), algSel,
      h('label', { for: 'replay-mpr' }, 'MPR'), mprSel,
      h('label', { for: 'replay-iteration' }, `Iteration${Number.isFinite(perPoint) ? ` (0–${perPoint - 1})` : ''}`), itInput,
      h('button', { type: 'submit', class: 'primary' }, 'Show'));
    form.addEventListener('submit', (ev) => {
      ev.preventDefault();
      location.hash = replayHash(id, { algorithm: algSel.value, mpr: mprSel.value, iteration: itInput.value });
    });
    const info = h('div', { class: 'status', 'aria-live': 'polite' }, 'Recomputing the iteration…');
    const grid = h('div', { class: 'chart-grid wide' });
    const crashWrap = h('div', { class: 'table-wrap' });
    root.append(form, info, grid, h('h3', {}, 'Recorded crashes'), crashWrap);

    if (!algorithm || mpr === undefined) { info.textContent = 'This study has no algorithm or MPR to replay.'; return; }
    getTrajectory(id, { algorithm, mpr: formatMpr(mpr), iteration }).then(({ data: traj }) => {
      if (!alive) return;
      const cars = traj.cars || [];
      const layout = traj.layout || cars.filter((c) => c.car !== 1).map((c) => (c.type === 'ICV' ? 'I' : 'H')).join('');
      info.textContent = `${cars.length} cars; followers (cars 2–${cars.length}): ${layout} (H = HV, I = ICV); ${(traj.crashes || []).length} recorded crashes; time step ${traj.dt_s} s.`;
      const onError = (e) => ctx.reportError(e, 'A chart failed to render');
      const st = new ChartSlot(grid, 'space-time', { onError });
      st.fileStem = `study-${id}-${algorithm}-mpr-${formatMpr(mpr)}-it-${iteration}-space-time`;
      const sp = new ChartSlot(grid, 'speed', { onError });
      sp.fileStem = `study-${id}-${algorithm}-mpr-${formatMpr(mpr)}-it-${iteration}-speed`;
      slots.push(st, sp);
      st.update(spaceTimeSpec(traj));
      sp.update(speedSpec(traj));
      const crashes = traj.crashes || [];
      if (!crashes.length) { crashWrap.replaceChildren(h('p', {}, 'No recorded crash in this iteration.')); return; }
      const cols = [...new Set(crashes.flatMap((c) => Object.keys(c)))];
      crashWrap.replaceChildren(h('table', { class: 'data' },
        h('thead', {}, h('tr', {}, cols.map((c) => h('th', { scope: 'col' }, c)))),
        h('tbody', {}, crashes.map((c) => h('tr', {}, cols.map((k) => h('td', {}, formatNumber(c[k]))))))));
    }).catch((e) => {
      if (!alive) return;
      clear(info).append(errorBox(e, 'Could not load the trajectory'));
    });
  }).catch((e) => {
    if (!alive) return;
    clear(status).append(errorBox(e, 'Could not load the study'));
  });

  return () => { alive = false; for (const s of slots) s.destroy(); };
}
