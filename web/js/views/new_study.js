// View "New study" (#/new): algorithms, MPR range or list, iterations, seed, and
// every model parameter from GET /api/v1/algorithms. Validation is the server's:
// its errors[{field, message}] are shown next to the fields they name.

import { getAlgorithms, createStudy, ApiError } from '../api.js';
import { buildStudyRequest, fieldTarget, groupParameters, orderAlgorithms, parameterHint, paperPreset } from '../study_form.js';
import { studyHash } from '../routes.js';
import { h, clear, errorBox } from '../dom.js';

function fieldBlock(id, labelText, control, hintText) {
  const hint = hintText ? h('p', { class: 'hint', id: `${id}-hint` }, hintText) : null;
  const err = h('p', { class: 'field-error', id: `${id}-error`, 'aria-live': 'polite' });
  control.id = id;
  control.setAttribute('aria-describedby', [hint && hint.id, err.id].filter(Boolean).join(' '));
  return h('div', { class: 'field', dataset: { field: id } }, h('label', { for: id }, labelText), control, hint, err);
}

function paramControl(p) {
  if (p.kind === 'choice' && Array.isArray(p.choices)) {
    const sel = h('select', { name: p.key, dataset: { param: p.key } });
    for (const c of p.choices) {
      const o = h('option', { value: String(c) }, String(c));
      if (c === p.default) o.selected = true;
      sel.append(o);
    }
    return sel;
  }
  const attrs = { name: p.key, type: 'text', inputmode: 'decimal', dataset: { param: p.key }, autocomplete: 'off' };
  if (p.default !== undefined && p.default !== null) attrs.placeholder = String(p.default);
  return h('input', attrs);
}

export function render(root, _route, ctx) {
  ctx.setTitle('New study');
  root.append(h('h2', {}, 'New study'));
  const status = h('div', { class: 'status', 'aria-live': 'polite' }, 'Loading the algorithms and parameters…');
  root.append(status);
  let alive = true;

  getAlgorithms().then(({ data: catalogue }) => {
    if (!alive) return;
    clear(status);
    root.append(buildForm(catalogue, ctx));
  }).catch((e) => {
    if (!alive) return;
    clear(status);
    status.append(errorBox(e, 'Could not load the algorithms'));
  });
  return () => { alive = false; };
}

function buildForm(catalogue, ctx) {
  // The paper's four first, then the literature's baselines (ACC, the CACCs).
  const algorithms = orderAlgorithms(catalogue.algorithms || []);
  const preset = paperPreset(algorithms);
  const parameters = catalogue.parameters || [];
  const form = h('form', { id: 'new-study', novalidate: true, class: 'form' });
  const formError = h('div', { class: 'form-error', 'aria-live': 'assertive' });

  const name = h('input', { type: 'text', name: 'name', autocomplete: 'off', placeholder: 'e.g. SD vs DB, default model' });

  const algoSet = h('fieldset', { id: 'algorithms', class: 'field algorithms', dataset: { field: 'algorithms' }, 'aria-describedby': 'algorithms-error' },
    h('legend', {}, 'Algorithms'));
  algorithms.forEach((a, i) => {
    if (i === 0 || a.paper !== algorithms[i - 1].paper) {
      algoSet.append(h('p', { class: 'hint' }, a.paper ? 'The paper\'s algorithms' : 'Baselines from the literature (Plexe, SUMO)'));
    }
    const id = `algo-${a.name}`;
    const box = h('input', { type: 'checkbox', id, name: 'algorithm', value: a.name });
    if (i === 0) box.checked = true;
    algoSet.append(h('div', { class: 'check' }, box, h('label', { for: id }, h('strong', {}, a.name), a.description ? ` — ${a.description}` : '')));
  });
  algoSet.append(h('p', { class: 'field-error', id: 'algorithms-error', 'aria-live': 'polite' }));

  // The human driver model (hv.model), one option per row of the driver
  // catalogue, the paper's first; the rest of its parameters stay under Advanced.
  const driverParam = parameters.find((p) => p.key === 'hv.model');
  const driverModels = catalogue.driver_models || [];
  let driverBlock = null;
  if (driverParam) {
    const sel = paramControl(driverParam);
    for (const o of sel.options) {
      const row = driverModels.find((d) => d.name === o.value);
      if (row && row.description) o.textContent = `${o.value} — ${row.description}`;
    }
    driverBlock = fieldBlock('param-hv.model', 'Human driver model (hv.model)', sel,
      'The paper\'s stimulus–response model, or IDM, Gipps or OVM behind each driver\'s reaction time (their parameters: Advanced, hv.idm.*, hv.gipps.*, hv.ovm.*).');
  }

  const mpr = h('input', { type: 'text', name: 'mpr', value: '0:1:0.1', autocomplete: 'off' });
  const iterations = h('input', { type: 'number', name: 'iterations', value: '1000', min: '1', step: '1' });
  const seed = h('input', { type: 'number', name: 'seed', step: '1', placeholder: 'chosen by the server' });

  const advanced = h('details', { class: 'advanced' }, h('summary', {}, `Advanced: model parameters (${parameters.length})`),
    h('p', { class: 'hint' }, 'Leave a field empty to keep its default. Only changed values are sent.'));
  for (const { group, params } of groupParameters(parameters)) {
    const fs = h('fieldset', { class: 'param-group' }, h('legend', {}, group));
    for (const p of params) {
      if (driverBlock && p.key === 'hv.model') continue; // offered above
      const hint = [parameterHint(p), p.description].filter(Boolean).join(' — ');
      fs.append(fieldBlock(`param-${p.key}`, p.key, paramControl(p), hint));
    }
    advanced.append(fs);
  }

  const submit = h('button', { type: 'submit', class: 'primary' }, 'Submit study');
  // The paper's design in one click; the parameters stay as they are (defaults
  // unless changed), the seed too.
  const presetButton = h('button', { type: 'button', id: 'preset-paper' }, 'Reproduce the paper');
  presetButton.addEventListener('click', () => {
    name.value = preset.name;
    for (const box of algoSet.querySelectorAll('input[type=checkbox]')) box.checked = preset.algorithms.includes(box.value);
    mpr.value = preset.mpr;
    iterations.value = preset.iterations;
    submit.focus();
  });
  form.append(
    h('div', { class: 'actions preset' }, presetButton,
      h('p', { class: 'hint' }, 'Fills in the paper\'s experiment: DB, SD, SMC and TKED at MPR 0, 0.1, …, 1 with 1000 iterations each (the paper ran 100 for TKED; one study runs every point alike).')),
    fieldBlock('study-name', 'Name (optional)', name),
    algoSet,
    ...(driverBlock ? [driverBlock] : []),
    fieldBlock('mpr', 'MPR (market penetration rate of ICVs)', mpr, 'A range from:to:step, inclusive (0:1:0.1 gives 0, 0.1, …, 1), or a list such as 0, 0.5, 1.'),
    fieldBlock('iterations', 'Iterations per algorithm and MPR', iterations),
    fieldBlock('seed', 'Seed (optional)', seed, 'The same seed and parameters give the same results.'),
    advanced,
    formError,
    h('div', { class: 'actions' }, submit),
  );

  const paramKeys = parameters.map((p) => p.key);
  const clearErrors = () => {
    clear(formError);
    for (const e of form.querySelectorAll('.field-error')) e.textContent = '';
    for (const e of form.querySelectorAll('[aria-invalid]')) e.removeAttribute('aria-invalid');
  };
  const flag = (target, message) => {
    let errId; let control;
    if (target.kind === 'param') {
      errId = `param-${target.key}-error`;
      control = document.getElementById(`param-${target.key}`);
      advanced.open = true;
    } else if (target.key === 'name') {
      errId = 'study-name-error'; control = name;
    } else {
      errId = `${target.key}-error`; control = document.getElementById(target.key);
    }
    const el = document.getElementById(errId);
    if (!el) return false;
    el.textContent = el.textContent ? `${el.textContent} ${message}` : message;
    if (control) control.setAttribute('aria-invalid', 'true');
    return true;
  };

  form.addEventListener('submit', async (ev) => {
    ev.preventDefault();
    clearErrors();
    const values = {
      name: name.value,
      algorithms: [...algoSet.querySelectorAll('input[type=checkbox]:checked')].map((b) => b.value),
      mpr: mpr.value,
      iterations: iterations.value,
      seed: seed.value,
      params: Object.fromEntries([...form.querySelectorAll('[data-param]')].map((c) => [c.dataset.param, c.value])),
    };
    let body;
    try {
      body = buildStudyRequest(values, parameters);
    } catch (e) {
      flag({ kind: 'field', key: 'mpr' }, e.message);
      mpr.focus();
      return;
    }
    submit.disabled = true;
    submit.textContent = 'Submitting…';
    try {
      const { data: created } = await createStudy(body);
      location.hash = studyHash(created.id);
    } catch (e) {
      const unplaced = [];
      for (const fe of (e instanceof ApiError ? e.errors : [])) {
        const target = fieldTarget(fe.field, paramKeys);
        // "mpr.step" or "algorithms[1]" is shown at the mpr / algorithms field: keep its name.
        const text = fe.message || 'invalid value';
        const shown = target && target.kind === 'field' && fe.field !== target.key ? `${fe.field}: ${text}` : text;
        if (!target || !flag(target, shown)) unplaced.push(fe);
      }
      const shown = Object.assign(new Error(e.message), { errors: unplaced });
      formError.append(errorBox(shown, 'The study was not accepted'));
      const firstInvalid = form.querySelector('[aria-invalid=true]');
      (firstInvalid || formError).focus?.();
    } finally {
      submit.disabled = false;
      submit.textContent = 'Submit study';
    }
  });
  return form;
}
