// The page over TLS: `lightcast serve --tls-cert --tls-key` with a fresh
// self-signed certificate (openssl), headless chromium told to accept it.
// Checks that https serves the page and /status, that the page opens wss://
// on the same port and decodes lightmap frames, and that plain http on that
// port gets no page.
//   node tests/web/tls_test.mjs build/bin/lightcast
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { request as httpsRequest } from 'node:https';
import { request as httpRequest } from 'node:http';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { launch, waitFor } from './browser.mjs';
import { startServer } from './server.mjs';

const binary = process.argv[2];
if (!binary) { console.error('usage: node tls_test.mjs path/to/lightcast'); process.exit(2); }
let failures = 0;
const check = (ok, what) => { console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); if (!ok) failures++; };

const dir = mkdtempSync(join(tmpdir(), 'lightcast-tls-'));
const cert = join(dir, 'cert.pem'), key = join(dir, 'key.pem');
execFileSync('openssl', ['req', '-x509', '-newkey', 'rsa:2048', '-nodes', '-keyout', key, '-out', cert, '-days', '1',
                         '-subj', '/CN=127.0.0.1', '-addext', 'subjectAltName=IP:127.0.0.1'], { stdio: 'ignore' });

const get = (request, url) => new Promise((resolve) => {
  const req = request(url, { rejectUnauthorized: false, timeout: 5000 }, (res) => {
    let body = '';
    res.on('data', (d) => { body += d; });
    res.on('end', () => resolve({ status: res.statusCode, body }));
  });
  req.on('error', (e) => resolve({ status: 0, error: e.message }));
  req.on('timeout', () => { req.destroy(); resolve({ status: 0, error: 'timeout' }); });
  req.end();
});

const server = await startServer(binary, ['--scene', 'builtin:cornell', '--lightmap', '64', '--voxels', '32', '--fps', '20',
                                          '--tls-cert', cert, '--tls-key', key]);
const browser = await launch({ width: 320, height: 240 });
try {
  check(server.url.startsWith('https://'), `the server prints an https URL (${server.url})`);
  const status = await get(httpsRequest, `${server.url}status`);
  check(status.status === 200 && JSON.parse(status.body).tls === true, `GET /status over https: ${status.status}, tls ${status.body && JSON.parse(status.body).tls}`);
  const plain = await get(httpRequest, `http://127.0.0.1:${server.port}/`);
  check(plain.status !== 200, `plain http on the TLS port gets no page (${plain.status || plain.error})`);

  await browser.page.goto(`${server.url}?size=240x180`);
  await waitFor(browser.page, () => window.lightcast?.status().decoded >= 1, { what: 'a frame decoded over wss', timeout: 90000 });
  const st = await browser.page.evaluate(() => ({ ...window.lightcast.status(), protocol: location.protocol }));
  check(st.protocol === 'https:' && st.decoded >= 1, `the page over ${st.protocol} decoded ${st.decoded} frame(s) from wss://`);
  const errors = browser.console.filter((m) => m.type === 'error');
  check(errors.length === 0, `no console errors${errors.length ? ': ' + JSON.stringify(errors) : ''}`);
} catch (e) {
  console.log(`FAIL ${e.message}`);
  failures++;
} finally {
  await browser.close();
  const code = await server.stop();
  check(code === 0, `the server exits 0 on SIGTERM (${code})`);
  rmSync(dir, { recursive: true, force: true });
}
console.log(failures ? `${failures} check(s) failed` : 'all TLS checks passed');
process.exit(failures ? 1 : 0);
