// web/js/api.js against a real `platoonlab serve --auth on` (temporary database,
// free loopback port, a token from `platoonlab token create`): the Bearer header,
// conditional GETs answered 304, the server's problem+json handed on as ApiError,
// and every call resolving to the one Reply shape {status, data, changed}.
// Usage: node tests/web/api.test.mjs <platoonlab binary>
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

import { freePort } from './harness.mjs';

const binary = process.argv[2];
if (!binary) { console.error('usage: node api.test.mjs <platoonlab binary>'); process.exit(2); }

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'platoonlab-api-'));
const db = path.join(tmp, 't.sqlite');
let server;
let base;
let api;

// The page's storage, for node: api.js keeps the token in localStorage.
const store = new Map();
globalThis.localStorage = {
  getItem: (k) => (store.has(k) ? store.get(k) : null),
  setItem: (k, v) => store.set(k, String(v)),
  removeItem: (k) => store.delete(k),
};
// api.js uses page-relative URLs; in node they are resolved against the server.
const nodeFetch = globalThis.fetch;
const sent = [];
globalThis.fetch = (url, init) => { sent.push({ url, init }); return nodeFetch(new URL(url, base), init); };

let token;
before(async () => {
  const out = execFileSync(binary, ['token', 'create', '--db', db, '--user', 'alice'], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
  token = out.trim().split('\n').at(-1).trim();
  const port = await freePort();
  base = `http://127.0.0.1:${port}`;
  server = spawn(binary, ['serve', '--listen', `127.0.0.1:${port}`, '--db', db, '--workers', '1', '--auth', 'on'], { stdio: 'ignore' });
  const end = Date.now() + 20000;
  for (;;) {
    try { if ((await nodeFetch(`${base}/healthz`)).status === 200) break; } catch { /* not yet */ }
    if (Date.now() > end || server.exitCode !== null) throw new Error('platoonlab serve did not come up');
    await new Promise((r) => setTimeout(r, 100));
  }
  api = await import('../../web/js/api.js');
});

after(() => {
  server?.kill('SIGKILL');
  fs.rmSync(tmp, { recursive: true, force: true });
});

test('without a token the server says 401 and the ApiError carries its words', async () => {
  api.setToken('');
  await assert.rejects(api.listStudies(), (e) => {
    assert.ok(e instanceof api.ApiError);
    assert.equal(e.status, 401);
    assert.match(e.message, /^Unauthorized/);
    return true;
  });
  assert.equal(sent.at(-1).init.headers.Authorization, undefined);
});

test('the stored token is sent as a Bearer header and accepted', async () => {
  api.setToken(token);
  assert.equal(store.size, 1);
  const list = (await api.listStudies({ limit: 5 })).data;
  assert.ok(Array.isArray(list.studies));
  assert.equal(sent.at(-1).init.headers.Authorization, `Bearer ${token}`);
});

test('validation errors come back per field', async () => {
  api.setToken(token);
  await assert.rejects(api.createStudy({ algorithms: ['SD'], mpr: [0, 2], iterations: 0 }), (e) => {
    assert.equal(e.status, 400);
    const fields = e.errors.map((x) => x.field).sort();
    assert.deepEqual(fields, ['iterations', 'mpr']);
    assert.ok(e.errors.every((x) => x.message.length > 0));
    return true;
  });
});

test('a created study is polled with If-None-Match; an unchanged one answers 304', async () => {
  api.setToken(token);
  const created = (await api.createStudy({ name: 'api test', algorithms: ['SD'], mpr: [0, 1], iterations: 20, seed: 3 })).data;
  assert.equal(created.owner, 'alice');
  let study;
  for (let i = 0; i < 100; i++) {
    study = (await api.getStudy(created.id)).data;
    if (study.status === 'successful') break;
    await new Promise((r) => setTimeout(r, 100));
  }
  assert.equal(study.status, 'successful');
  const first = await api.getSummary(created.id);
  const again = await api.getSummary(created.id);
  assert.ok(sent.at(-1).init.headers['If-None-Match'], 'the second GET is conditional');
  assert.equal(again.changed, false);
  assert.deepEqual(again.data, first.data);
  assert.equal(first.data.points.length, 2);
  const traj = (await api.getTrajectory(created.id, { algorithm: 'SD', mpr: '1', iteration: 0 })).data;
  assert.equal(traj.cars.length, 11);
  // The claims are stored a moment after the last chunk: 503 until then.
  let claims = null;
  for (let i = 0; i < 100 && !claims; i++) {
    try { claims = await api.getClaims(created.id); } catch (e) {
      assert.ok(e instanceof api.ApiError && e.status === 503, String(e));
      await new Promise((r) => setTimeout(r, 50));
    }
  }
  assert.equal(claims.status, 200);
  assert.equal(claims.data.schema, 'platoonlab.claims/1');
  assert.equal(claims.data.claims.length, 14);
});

test('every call resolves to {status, data, changed}; a 304 says so with the cached body', async () => {
  api.setToken(token);
  const shape = (r) => Object.keys(r).sort();
  const algorithms = await api.getAlgorithms();
  assert.deepEqual(shape(algorithms), ['changed', 'data', 'status']);
  assert.ok(Array.isArray(algorithms.data.algorithms));
  const created = await api.createStudy({ algorithms: ['SD'], mpr: [0], iterations: 200000, seed: 4 });
  assert.deepEqual(shape(created), ['changed', 'data', 'status']);
  assert.equal(created.status, 201);
  assert.equal(created.changed, true);
  const id = created.data.id;
  const list = await api.listStudies({ limit: 5 });
  assert.deepEqual(shape(list), ['changed', 'data', 'status']);
  const first = await api.getStudy(id);
  assert.equal(first.status, 200);
  const cancelled = await api.cancelStudy(id);
  assert.deepEqual(shape(cancelled), ['changed', 'data', 'status']);
  assert.equal(cancelled.status, 200);
  assert.equal(String(cancelled.data.id), String(id));
  let before;
  let again;
  for (let i = 0; i < 100; i++) { // until the cancelled study stops changing
    before = await api.getStudy(id);
    again = await api.getStudy(id);
    if (!again.changed) break;
    await new Promise((r) => setTimeout(r, 100));
  }
  assert.equal(again.status, 304);
  assert.equal(again.changed, false);
  assert.deepEqual(again.data, before.data);
  await assert.rejects(api.getStudy(999999), (e) => e instanceof api.ApiError && e.status === 404);
  await assert.rejects(api.getClaims(id), (e) => e instanceof api.ApiError && e.status === 409 && /dismissed/.test(e.message));
});

// ---- Sweeps: getCompare, getDifferences, getSensitivity (web/js/api.js).
test('a sweep study: two points compared, every point against a baseline, no sensitivity document', async () => {
  api.setToken(token);
  const key = 'hv.reaction_time_s.mean';
  const created = await api.createStudy({ algorithms: ['SD'], mpr: [0.5], iterations: 20, seed: 3, sweep: [{ key, values: [0.8, 1.6] }] });
  const id = created.data.id;
  for (let i = 0; i < 300; i++) {
    const s = await api.getStudy(id);
    if (!['accepted', 'running'].includes(s.data.status)) break;
    await new Promise((r) => setTimeout(r, 100));
  }
  const a = `SD@0.5@${key}=1.6`;
  const b = `SD@0.5@${key}=0.8`;
  const cmp = await api.getCompare(id, { a, b, metric: 'crash_rate' });
  assert.deepEqual(Object.keys(cmp).sort(), ['changed', 'data', 'status']);
  assert.equal(cmp.data.a, a);
  assert.equal(cmp.data.n, 20);
  const diff = await api.getDifferences(id, { baseline: b, metric: 'crash_rate', algorithm: 'SD', mpr: '0.5' });
  assert.equal(diff.data.points.length, 2);
  const there = diff.data.points.find((p) => p.sweep[key] === 1.6);
  assert.equal(there.difference, cmp.data.difference);
  assert.ok(sent.some((s) => String(s.url).includes('/differences?') && String(s.url).includes('algorithm=SD')));
  await assert.rejects(api.getDifferences(id, { baseline: 'SD@0.5' }), (e) => e instanceof api.ApiError && e.status === 400
    && e.errors.some((x) => x.field === 'baseline'));
  // Not a sensitivity study: 404 (also where the server has no such endpoint).
  await assert.rejects(api.getSensitivity(id), (e) => e instanceof api.ApiError && e.status === 404);
});
