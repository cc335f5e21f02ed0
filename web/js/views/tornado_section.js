// The study view's tornado charts for a sensitivity study ("kind":
// "sensitivity"): GET .../sensitivity answers the platoonlab.sensitivity/1
// document of `platoonlab sensitivity`; one tornado per measure (crash rate,
// energy loss), one-sided parameters marked. A 404 means the study is not a
// sensitivity study (the section stays hidden); 409/503 mean "not yet"; a
// document with "partial": true (a running study) is drawn and fetched again.

import { getSensitivity, ApiError } from '../api.js';
import { formatNumber } from '../format.js';
import { TORNADO_MEASURES, tornadoSpec } from '../specs/tornado.js';
import { ChartSlot, download } from '../charts.js';
import { h } from '../dom.js';

export function mountTornado(parent, { id, ctx, onChartError, stem }) {
  const section = h('section', { class: 'figure-group', id: 'fig-tornado', hidden: true }, h('h3', {}, 'Sensitivity'));
  const note = h('p', { class: 'status', id: 'tornado-note', 'aria-live': 'polite' });
  const jsonBtn = h('button', { type: 'button', disabled: true }, 'Download sensitivity.json');
  const grid = h('div', { class: 'chart-grid' });
  section.append(note, h('div', { class: 'actions' }, jsonBtn), grid);
  parent.prepend(section);
  // Made when the document arrives (a study of another kind has none).
  let slots = [];
  const ensureSlots = () => {
    if (!slots.length) {
      slots = TORNADO_MEASURES.map((m) => {
        const slot = new ChartSlot(grid, `tornado-${m.key}`, { onError: onChartError });
        slot.fileStem = `${stem()}-tornado-${m.key}`;
        return slot;
      });
    }
    return slots;
  };
  let doc = null;
  let state = 'unknown'; // unknown | none | waiting | done
  jsonBtn.addEventListener('click', () => download('sensitivity.json',
    new Blob([JSON.stringify(doc, null, 2)], { type: 'application/json' })));

  return {
    section,
    get state() { return state; },
    // Called on each poll with the study resource; fetches until it has the document.
    async poll(study) {
      if (state === 'done' || state === 'none') return;
      if (study.kind !== 'sensitivity') { state = 'none'; return; }
      section.hidden = false;
      try {
        const r = await getSensitivity(id);
        doc = r.data;
        // While the study runs the document is partial: drawn, and fetched again.
        state = doc.partial ? 'waiting' : 'done';
        jsonBtn.disabled = false;
        const one = (doc.parameters || []).filter((p) => p.one_sided).map((p) => p.key);
        note.textContent = `${doc.algorithm} at MPR ${formatNumber(doc.mpr)}, ${doc.iterations} iterations, seed ${doc.seed}: `
          + `each parameter moved one step down and up on the same platoons (relative step ${formatNumber(doc.relative_step)}); `
          + `bars are the paired change, lines its 95 % interval${one.length ? `; one-sided: ${one.join(', ')}` : ''}.${doc.partial ? ' Partial: the study is still running.' : ''}`;
        TORNADO_MEASURES.forEach((m, i) => ensureSlots()[i].update(tornadoSpec(doc, m.key)));
      } catch (e) {
        if (e instanceof ApiError && e.status === 404) { state = 'none'; section.hidden = true; return; }
        if (e instanceof ApiError && (e.status === 409 || e.status === 503)) {
          state = 'waiting';
          note.textContent = 'The tornado charts appear when the study has finished.';
          return;
        }
        state = 'none'; // reported once, not on every poll
        ctx.reportError(e, 'Could not load the sensitivity document');
      }
    },
    destroy() { for (const s of slots) s.destroy(); section.remove(); },
  };
}
