// The dashboard's hash routes: '#/…' -> {name, id, ids, query} and back.
// Pure: main.js reads location.hash, the views build links with the *Hash functions.

import { formatMpr } from './format.js';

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
  if (parts.length === 3 && parts[0] === 'studies' && parts[2] === 'paper') return { name: 'paper', id: parts[1], query };
  if (parts.length === 1 && parts[0] === 'compare') {
    const ids = (query.ids || '').split(',').map((s) => s.trim()).filter(Boolean);
    return { name: 'compare', ids, query };
  }
  if (parts.length === 2 && parts[0] === 'replay') return { name: 'replay', id: parts[1], query };
  return { name: 'notfound', path, query };
}

export function studyHash(id) { return `#/studies/${encodeURIComponent(id)}`; }
export function paperHash(id) { return `#/studies/${encodeURIComponent(id)}/paper`; }
export function compareHash(ids) { return `#/compare?ids=${ids.map(encodeURIComponent).join(',')}`; }
export function replayHash(id, { algorithm, mpr, iteration } = {}) {
  const q = new URLSearchParams();
  if (algorithm) q.set('algorithm', algorithm);
  if (mpr !== undefined && mpr !== null && mpr !== '') q.set('mpr', formatMpr(mpr));
  if (iteration !== undefined && iteration !== null && iteration !== '') q.set('iteration', String(iteration));
  const s = q.toString();
  return `#/replay/${encodeURIComponent(id)}${s ? `?${s}` : ''}`;
}
