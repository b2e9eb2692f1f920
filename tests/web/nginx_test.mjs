// Many scenes behind one address: scripts/serve-many starts two `lightcast
// serve` (builtin:cornell and builtin:cornell-glossy) and a real nginx in
// front; Chromium opens the lightcast page of one and the three.js example of
// the other through nginx's /s/<name>/ (page, scene, shaders, /ws upgrade), and
// /status, /metrics and /healthz answer per scene. SIGTERM stops them all.
// Exits 77 (ctest: skipped) where nginx is not installed.
//   node tests/web/nginx_test.mjs path/to/lightcast
import { spawn, spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launch, waitFor } from './browser.mjs';

const binary = process.argv[2];
if (!binary) { console.error('usage: node nginx_test.mjs path/to/lightcast'); process.exit(2); }
const root = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
const hasNginx = spawnSync('sh', ['-c', 'command -v nginx || test -x /usr/sbin/nginx'], { stdio: 'ignore' }).status === 0;
if (!hasNginx) {
  console.log('SKIP: nginx is not installed (apt-get install nginx; ./scripts/deps installs it)');
  process.exit(77);
}
let failures = 0;
const check = (ok, what) => { console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); if (!ok) failures++; };

// Its logs and nginx.conf, removed at the end unless a check failed.
const runDir = mkdtempSync(join(tmpdir(), 'lightcast-nginx-test-'));
const child = spawn(join(root, 'scripts', 'serve-many'),
                    ['--port', '0', '--run-dir', runDir, '--binary', binary, 'cornell=builtin:cornell', 'glossy=builtin:cornell-glossy',
                     '--', '--lightmap', '64', '--voxels', '32', '--fps', '20'],
                    { env: { ...process.env, EGL_PLATFORM: process.env.EGL_PLATFORM || 'surfaceless' }, stdio: ['ignore', 'pipe', 'pipe'] });
let log = '';
child.stdout.on('data', (d) => { log += d; });
child.stderr.on('data', (d) => { log += d; });
const exited = new Promise((resolve) => child.on('exit', (code, signal) => resolve({ code, signal })));
const base = await new Promise((resolve, reject) => {
  const timer = setTimeout(() => reject(new Error(`serve-many did not start in 180 s:\n${log}`)), 180000);
  const poll = setInterval(() => {
    const m = log.match(/serving 2 scene\(s\) on (http:\/\/[0-9.]+:\d+\/)/);
    if (m) { clearInterval(poll); clearTimeout(timer); resolve(m[1]); }
  }, 100);
  exited.then(({ code }) => { clearInterval(poll); clearTimeout(timer); reject(new Error(`serve-many exited (${code}):\n${log}`)); });
});
console.log(`serve-many: ${base}`);

const browser = await launch({ width: 400, height: 300 });
try {
  const index = await (await fetch(base)).text();
  check(index.includes('/s/cornell/') && index.includes('/s/glossy/'), 'the index lists both scenes');
  for (const [name, scene] of [['cornell', 'builtin:cornell'], ['glossy', 'builtin:cornell-glossy']]) {
    const health = await fetch(`${base}s/${name}/healthz`);
    check(health.status === 200 && (await health.text()) === 'ok\n', `/s/${name}/healthz answers ok through nginx`);
    const metrics = await (await fetch(`${base}s/${name}/metrics`)).text();
    check(metrics.includes(`lightcast_info{scene="${scene}"`), `/s/${name}/metrics is ${scene}'s server`);
  }
  const pageA = browser.page, pageB = await browser.newPage();
  await Promise.all([pageA.goto(`${base}s/cornell/?size=320x240&hud=0`), pageB.goto(`${base}s/glossy/examples/three/?size=320x240&hud=0`)]);
  for (const [page, what] of [[pageA, 'the lightcast page of /s/cornell/'], [pageB, 'the three.js example of /s/glossy/']]) {
    await waitFor(page, () => window.lightcast?.status().decoded >= 1 && window.lightcast.status().sceneLoaded,
                  { what: `a decoded frame on ${what}`, timeout: 90000 });
    const mean = await page.evaluate(() => window.lightcast.sample(0, 0, 1, 1));
    check(Math.max(...mean) > 10, `${what} streams through nginx and draws (mean RGB ${mean.map((v) => v.toFixed(0)).join(', ')})`);
  }
  for (const name of ['cornell', 'glossy']) {
    const st = await (await fetch(`${base}s/${name}/status`)).json();
    check(st.clients === 1 && st.frames_sent >= 1, `/s/${name}/ has its own client (${st.clients}, ${st.frames_sent} frame(s) sent)`);
  }
  const errors = browser.console.filter((m) => m.type === 'error');
  check(errors.length === 0, `no console errors${errors.length ? ': ' + JSON.stringify(errors) : ''}`);
} catch (e) {
  console.log(`FAIL ${e.message}`);
  failures++;
} finally {
  await browser.close();
  child.kill('SIGTERM');
  const timeout = new Promise((r) => setTimeout(() => r(null), 20000));
  const end = await Promise.race([exited, timeout]);
  check(end !== null && end.code === 0, `SIGTERM stops serve-many, its servers and nginx (exit ${end ? end.code : 'none in 20 s'})`);
  if (end === null) child.kill('SIGKILL');
}
if (failures) console.log(`${log}\nlogs and nginx.conf kept in ${runDir}`);
else rmSync(runDir, { recursive: true, force: true });
console.log(failures ? `${failures} check(s) failed` : 'all nginx checks passed');
process.exit(failures ? 1 : 0);
