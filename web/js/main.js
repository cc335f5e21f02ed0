// Routing and wiring: the hash names the view (#/new, #/studies, #/studies/{id},
// #/studies/{id}/paper, #/compare?ids=a,b, #/replay/{id}?algorithm=&mpr=&iteration=),
// each view module renders into <main> and returns a cleanup function that stops its
// polling.

import { getToken, setToken } from './api.js';
import { parseRoute } from './routes.js';
import { h, clear, errorBox } from './dom.js';
import * as newStudy from './views/new_study.js';
import * as studies from './views/studies.js';
import * as study from './views/study.js';
import * as paper from './views/paper.js';
import * as compare from './views/compare.js';
import * as replay from './views/replay.js';

const views = { new: newStudy, studies, study, paper, compare, replay };
const app = document.getElementById('app');
const notices = document.getElementById('notices');
let cleanup = null;

const ctx = {
  // Errors nobody else shows go to the banner; never swallowed.
  reportError(err, prefix) {
    const box = errorBox(err, prefix);
    const close = h('button', { type: 'button', class: 'small', 'aria-label': 'Dismiss message', onclick: () => box.remove() }, '×');
    box.prepend(close);
    notices.append(box);
  },
  setTitle(text) { document.title = text ? `${text} — PlatoonLab` : 'PlatoonLab'; },
};

function markNav(name) {
  for (const a of document.querySelectorAll('nav a[data-view]')) {
    if (a.dataset.view === name) a.setAttribute('aria-current', 'page');
    else a.removeAttribute('aria-current');
  }
}

function route() {
  if (cleanup) { try { cleanup(); } catch (e) { console.warn(e); } cleanup = null; }
  clear(notices);
  clear(app);
  const r = parseRoute(location.hash);
  markNav(['study', 'paper', 'replay'].includes(r.name) ? 'studies' : r.name);
  const view = views[r.name];
  if (!view) {
    ctx.setTitle('Not found');
    app.append(h('h2', {}, 'Page not found'), h('p', {}, 'No view at ', h('code', {}, location.hash), '. ', h('a', { href: '#/studies' }, 'Go to the studies.')));
    return;
  }
  try {
    cleanup = view.render(app, r, ctx) || null;
  } catch (e) {
    ctx.reportError(e, 'This view failed');
  }
  const heading = app.querySelector('h2');
  if (heading) { heading.tabIndex = -1; heading.focus({ preventScroll: true }); }
}

function initToken() {
  const form = document.getElementById('token-form');
  const input = document.getElementById('token');
  const state = document.getElementById('token-state');
  input.value = getToken();
  const show = () => { state.textContent = getToken() ? 'token saved in this browser' : 'no token (local server)'; };
  show();
  form.addEventListener('submit', (ev) => {
    ev.preventDefault();
    setToken(input.value.trim());
    show();
    route();
  });
}

window.addEventListener('hashchange', route);
window.addEventListener('unhandledrejection', (ev) => ctx.reportError(ev.reason, 'Unexpected error'));
initToken();
route();
