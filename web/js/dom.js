// Small DOM helpers shared by the views. Text always enters the DOM as text nodes
// (textContent); no markup is ever built from data.

export function h(tag, attrs = {}, ...children) {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === undefined || v === null || v === false) continue;
    if (k === 'class') el.className = v;
    else if (k === 'dataset') Object.assign(el.dataset, v);
    else if (k.startsWith('on') && typeof v === 'function') el.addEventListener(k.slice(2), v);
    else if (k in el && typeof v !== 'string') el[k] = v;
    else el.setAttribute(k, v === true ? '' : String(v));
  }
  append(el, children);
  return el;
}

export function append(el, children) {
  for (const c of children.flat(Infinity)) {
    if (c === undefined || c === null || c === false) continue;
    el.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return el;
}

export function clear(el) { el.replaceChildren(); return el; }

// An error message box (role=alert) with the server's title/detail and field errors.
export function errorBox(err, prefix) {
  const box = h('div', { class: 'error', role: 'alert' });
  box.append(h('strong', {}, prefix ? `${prefix}: ` : '', err && err.message ? err.message : String(err)));
  const errs = (err && err.errors) || [];
  if (errs.length) {
    box.append(h('ul', {}, errs.map((e) => h('li', {}, e.field ? `${e.field}: ` : '', e.message || ''))));
  }
  if (err && err.status === 401) {
    box.append(h('p', {}, 'This server needs an API token: paste yours into the "API token" field at the top and press Save.'));
  } else if (err && err.status === 403) {
    box.append(h('p', {}, 'Only the owner of a study (or an admin) may do that.'));
  }
  return box;
}

export function formatTime(iso) {
  if (!iso) return '—';
  const d = new Date(iso);
  if (Number.isNaN(d.getTime())) return String(iso);
  return d.toLocaleString(undefined, { dateStyle: 'medium', timeStyle: 'medium' });
}

export function progressBar(value, label) {
  const wrap = h('div', { class: 'progress' });
  const bar = h('progress', { max: '100', 'aria-label': label || 'progress' });
  bar.value = value;
  const text = h('span', { class: 'progress-text' });
  wrap.append(bar, text);
  return { wrap, bar, text };
}

export function setProgress(pb, value, text) {
  pb.bar.value = value;
  pb.bar.dataset.value = String(Math.floor(value));
  pb.text.textContent = text;
}

// setInterval that waits (ms: a number or a function giving the next delay) for the previous tick and stops when the view goes away.
export function poller(fn, ms) {
  let stopped = false;
  let timer = null;
  const tick = async () => {
    if (stopped) return;
    try { await fn(); } finally { if (!stopped) timer = setTimeout(tick, typeof ms === 'function' ? ms() : ms); }
  };
  timer = setTimeout(tick, 0);
  return () => { stopped = true; clearTimeout(timer); };
}
