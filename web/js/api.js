// The REST API of `platoonlab serve` (/api/v1), fetch only: no DOM, no charts.
//
// One shape for every call:
// - success resolves to a Reply `{ status, data, changed }`: `status` is the HTTP
//   status the server answered (a 304 included), `data` the parsed JSON body (null
//   when the answer has none, e.g. 204), `changed` false only when a conditional GET
//   was answered 304 and `data` is the cached body of the previous answer (polling
//   views skip re-rendering then);
// - every failure rejects with an ApiError: the server's problem+json document
//   (title, detail, errors[{field, message}]) so views show the server's own words,
//   status 0 when the server could not be reached, the answer's status when its body
//   is not JSON.

const BASE = '/api/v1';
const TOKEN_KEY = 'platoonlab.token';

export class ApiError extends Error {
  constructor(status, problem) {
    const title = (problem && problem.title) || `HTTP ${status}`;
    const detail = problem && problem.detail;
    super(detail ? `${title}: ${detail}` : title);
    this.name = 'ApiError';
    this.status = status;
    this.problem = problem || {};
    this.errors = Array.isArray(this.problem.errors) ? this.problem.errors : [];
  }
}

export function getToken() {
  try { return localStorage.getItem(TOKEN_KEY) || ''; } catch { return ''; }
}

export function setToken(token) {
  try {
    if (token) localStorage.setItem(TOKEN_KEY, token);
    else localStorage.removeItem(TOKEN_KEY);
  } catch { /* storage disabled: the token lives for this page only */ }
}

function headers(extra = {}) {
  const h = { Accept: 'application/json, application/problem+json', ...extra };
  const token = getToken();
  if (token) h.Authorization = `Bearer ${token}`;
  return h;
}

async function problemOf(res) {
  const text = await res.text().catch(() => '');
  try { return JSON.parse(text); } catch { return { title: res.statusText || `HTTP ${res.status}`, detail: text.slice(0, 300) }; }
}

async function send(method, path, { body, extraHeaders } = {}) {
  let res;
  try {
    res = await fetch(path, {
      method,
      cache: 'no-store',
      headers: headers(body !== undefined ? { 'Content-Type': 'application/json', ...extraHeaders } : extraHeaders),
      body: body !== undefined ? JSON.stringify(body) : undefined,
    });
  } catch (e) {
    throw new ApiError(0, { title: 'Server unreachable', detail: String(e && e.message || e) });
  }
  return res;
}

// A successful answer's body: JSON, or null when there is none.
async function bodyOf(res) {
  const text = await res.text().catch(() => '');
  if (text === '') return null;
  try { return JSON.parse(text); } catch (e) {
    throw new ApiError(res.status, { title: 'Unreadable answer', detail: String(e && e.message || e) });
  }
}

// Conditional GET cache: URL -> {etag, data}. A 304 answer returns the cached body
// with changed=false.
const etagCache = new Map();

// The one place a request becomes a Reply or an ApiError.
async function request(method, path, { body } = {}) {
  const cached = method === 'GET' ? etagCache.get(path) : undefined;
  const res = await send(method, path, { body, extraHeaders: cached ? { 'If-None-Match': cached.etag } : {} });
  if (res.status === 304 && cached) return { status: 304, data: cached.data, changed: false };
  if (!res.ok) throw new ApiError(res.status, await problemOf(res));
  const data = await bodyOf(res);
  const etag = method === 'GET' ? res.headers.get('ETag') : null;
  if (etag) etagCache.set(path, { etag, data });
  return { status: res.status, data, changed: true };
}

export function getAlgorithms() {
  return request('GET', `${BASE}/algorithms`);
}

export function studiesPath(query = {}) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(query)) if (v !== undefined && v !== null && v !== '') q.set(k, v);
  const s = q.toString();
  return `${BASE}/studies${s ? `?${s}` : ''}`;
}

// `next` is the server's own link (absolute or relative); it is followed as given.
export function listStudies(queryOrNext = {}) {
  const path = typeof queryOrNext === 'string' ? queryOrNext : studiesPath(queryOrNext);
  return request('GET', path);
}

export function getStudy(id) {
  return request('GET', `${BASE}/studies/${encodeURIComponent(id)}`);
}

// platoonlab.summary/2 by default: summary/1 and the surrogate safety measures.
export function getSummary(id, { schema = 2 } = {}) {
  return request('GET', `${BASE}/studies/${encodeURIComponent(id)}/summary?schema=${encodeURIComponent(schema)}`);
}

// 409 while the study is not successful, 503 for the moment between its last
// chunk and its stored claims.
export function getClaims(id) {
  return request('GET', `${BASE}/studies/${encodeURIComponent(id)}/claims`);
}

export function createStudy(body) {
  return request('POST', `${BASE}/studies`, { body });
}

export function cancelStudy(id) {
  return request('DELETE', `${BASE}/studies/${encodeURIComponent(id)}`);
}

export function getTrajectory(id, { algorithm, mpr, iteration }) {
  const q = new URLSearchParams({ algorithm, mpr: String(mpr), iteration: String(iteration) });
  return request('GET', `${BASE}/studies/${encodeURIComponent(id)}/trajectory?${q}`);
}

// ---- Sweeps: two points compared, every point against a baseline point.
// Points are named as web/js/sweep.js's pointName: "SD@0.5@hv.reaction_time_s.mean=1.2".
export function getCompare(id, { a, b, metric = 'crash_rate' }) {
  const q = new URLSearchParams({ a, b, metric });
  return request('GET', `${BASE}/studies/${encodeURIComponent(id)}/compare?${q}`);
}

// `filters`: algorithm, mpr (each optional) to bound the points answered.
export function getDifferences(id, { baseline, metric = 'crash_rate', ...filters }) {
  const q = new URLSearchParams({ baseline, metric });
  for (const [k, v] of Object.entries(filters)) if (v !== undefined && v !== null && v !== '') q.set(k, String(v));
  return request('GET', `${BASE}/studies/${encodeURIComponent(id)}/differences?${q}`);
}

// platoonlab.sensitivity/1 of a sensitivity study; 404 for a study of another kind.
export function getSensitivity(id) {
  return request('GET', `${BASE}/studies/${encodeURIComponent(id)}/sensitivity`);
}
