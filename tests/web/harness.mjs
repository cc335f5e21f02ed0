// What the dashboard's end-to-end tests share: a counter of checks that prints
// one line per check and "N passed, M failed" at the end; a free loopback port;
// a `platoonlab serve` on it with a temporary database; waits for its health and
// for a study's end; and Debian's Chromium, headless, through playwright-core.
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import net from 'node:net';
import path from 'node:path';

export const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// check(name, ok, detail) prints "ok - name" or "not ok - name: detail" and
// returns ok; fail(line) counts a failure that is not a check; finish() prints
// the totals and returns the exit code (1 when anything failed).
export function makeChecks() {
  let passed = 0;
  let failed = 0;
  return {
    check(name, ok, detail = '') {
      if (ok) { passed += 1; console.log(`ok - ${name}`); } else { failed += 1; console.log(`not ok - ${name}${detail ? `: ${detail}` : ''}`); }
      return ok;
    },
    fail(line) { failed += 1; console.log(`not ok - ${line}`); },
    finish() { console.log(`${passed} passed, ${failed} failed`); return failed ? 1 : 0; },
  };
}

export function freePort() {
  return new Promise((resolve, reject) => {
    const srv = net.createServer();
    srv.unref();
    srv.on('error', reject);
    srv.listen(0, '127.0.0.1', () => { const { port } = srv.address(); srv.close(() => resolve(port)); });
  });
}

export async function waitHealthy(base, server, ms) {
  const end = Date.now() + ms;
  while (Date.now() < end) {
    if (server.exitCode !== null) throw new Error(`server exited with code ${server.exitCode}`);
    try {
      if ((await fetch(`${base}/healthz`)).status === 200) return;
    } catch { /* not listening yet */ }
    await sleep(100);
  }
  throw new Error(`GET /healthz did not answer 200 within ${ms} ms`);
}

export async function waitStudy(base, id, ms) {
  const end = Date.now() + ms;
  for (;;) {
    const s = await (await fetch(`${base}/api/v1/studies/${id}`)).json();
    if (!['accepted', 'running'].includes(s.status)) return s;
    if (Date.now() > end) throw new Error(`study ${id} still ${s.status} after ${ms} ms`);
    await sleep(200);
  }
}

// `platoonlab serve` on a free loopback port over `dbPath`, serving `webDir`
// with 2 workers: {base, server, log() (what it printed), stop() (SIGTERM, then
// SIGKILL after 6 s)}.
export async function startServer(binary, webDir, dbPath) {
  const port = await freePort();
  const base = `http://127.0.0.1:${port}`;
  let log = '';
  const server = spawn(binary, ['serve', '--listen', `127.0.0.1:${port}`, '--db', dbPath,
    '--web', webDir, '--workers', '2'], { stdio: ['ignore', 'pipe', 'pipe'] });
  server.stdout.on('data', (d) => { log += d; });
  server.stderr.on('data', (d) => { log += d; });
  const stop = async () => {
    if (server.exitCode === null && server.signalCode === null) {
      server.kill('SIGTERM');
      const end = Date.now() + 6000;
      while (server.exitCode === null && server.signalCode === null && Date.now() < end) await sleep(50);
      if (server.exitCode === null && server.signalCode === null) server.kill('SIGKILL');
    }
  };
  return { base, server, log: () => log, stop };
}

// Headless Chromium from web/node_modules' playwright-core, without the
// browser's own network traffic (updates, sync, QUIC).
export async function launchChromium(webDir) {
  const require = createRequire(path.join(webDir, 'package.json'));
  const { chromium } = require('playwright-core');
  return chromium.launch({
    executablePath: CHROMIUM, headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
}
