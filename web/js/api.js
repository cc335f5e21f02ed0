// The REST API of `platoonlab serve` (/api/v1), fetch only: no DOM, no charts.
// Every failure becomes an ApiError carrying the server's problem+json document,
// so views can show the server's own words (title, detail, errors[{field, message}]).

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

async function request(method, path, { body, extraHeaders } = {}) {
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

// Conditional GET cache: URL -> {etag, data}. A 304 answer returns the cached body
// with changed=false, so polling views can skip re-rendering.
const etagCache = new Map();

export async function getJSON(path) {
  const cached = etagCache.get(path);
  const res = await request('GET', path, { extraHeaders: cached ? { 'If-None-Match': cached.etag } : {} });
  if (res.status === 304 && cached) return { data: cached.data, changed: false };
  if (!res.ok) throw new ApiError(res.status, await problemOf(res));
  const data = await res.json();
  const etag = res.headers.get('ETag');
  if (etag) etagCache.set(path, { etag, data });
  return { data, changed: true };
}

export async function getAlgorithms() {
  return (await getJSON(`${BASE}/algorithms`)).data;
}

export function studiesPath(query = {}) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(query)) if (v !== undefined && v !== null && v !== '') q.set(k, v);
  const s = q.toString();
  return `${BASE}/studies${s ? `?${s}` : ''}`;
}

// `next` is the server's own link (absolute or relative); it is followed as given.
export async function listStudies(queryOrNext = {}) {
  const path = typeof queryOrNext === 'string' ? queryOrNext : studiesPath(queryOrNext);
  return (await getJSON(path)).data;
}

export function getStudy(id) {
  return getJSON(`${BASE}/studies/${encodeURIComponent(id)}`);
}

export function getSummary(id) {
  return getJSON(`${BASE}/studies/${encodeURIComponent(id)}/summary`);
}

export async function createStudy(body) {
  const res = await request('POST', `${BASE}/studies`, { body });
  if (!res.ok) throw new ApiError(res.status, await problemOf(res));
  return res.json();
}

export async function cancelStudy(id) {
  const res = await request('DELETE', `${BASE}/studies/${encodeURIComponent(id)}`);
  if (!res.ok) throw new ApiError(res.status, await problemOf(res));
  return res.status === 204 ? null : res.json().catch(() => null);
}

export async function getTrajectory(id, { algorithm, mpr, iteration }) {
  const q = new URLSearchParams({ algorithm, mpr: String(mpr), iteration: String(iteration) });
  return (await getJSON(`${BASE}/studies/${encodeURIComponent(id)}/trajectory?${q}`)).data;
}
