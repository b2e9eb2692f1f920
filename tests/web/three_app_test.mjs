// docs/three.md's walkthrough, for real: its index.html and main.js blocks
// (the code blocks starting "<!-- index.html -->" and "// main.js") go into an
// empty folder whose node_modules hold three.js (web/examples/three's, pinned)
// and lightcast-three (web/three), a static server of this test serves it on
// a second origin, and a `lightcast serve --allow-origin` that origin streams
// builtin:cornell. Chromium must decode lightmap frames and draw a lit picture.
//   node tests/web/three_app_test.mjs path/to/lightcast
import { createServer } from 'node:http';
import { mkdtempSync, mkdirSync, readFileSync, rmSync, symlinkSync, writeFileSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, extname, join, normalize } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launch, waitFor } from './browser.mjs';
import { startServer } from './server.mjs';

const binary = process.argv[2];
if (!binary) { console.error('usage: node three_app_test.mjs path/to/lightcast'); process.exit(2); }
const root = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
let failures = 0;
const check = (ok, what) => { console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); if (!ok) failures++; };

// The doc's code blocks, by their first line (indented inside a list item).
const doc = readFileSync(join(root, 'docs', 'three.md'), 'utf8');
const blocks = [...doc.matchAll(/^( *)```(?:html|js)\n([\s\S]*?)^\1```/gm)].map(([, indent, body]) =>
  body.split('\n').map((l) => l.slice(indent.length)).join('\n'));
const file = (marker) => blocks.find((b) => b.startsWith(marker));
const html = file('<!-- index.html -->'), js = file('// main.js');
check(html && js, 'docs/three.md has the index.html and main.js blocks');

const app = mkdtempSync(join(tmpdir(), 'lightcast-three-app-'));
writeFileSync(join(app, 'index.html'), html ?? '');
writeFileSync(join(app, 'main.js'), js ?? '');
mkdirSync(join(app, 'node_modules'));
const three = join(root, 'web', 'examples', 'three', 'node_modules', 'three');
if (!existsSync(three)) { console.log(`FAIL ${three} is missing: run ./scripts/deps`); process.exit(1); }
symlinkSync(three, join(app, 'node_modules', 'three'));                      // npm install three@0.187.0
symlinkSync(join(root, 'web', 'three'), join(app, 'node_modules', 'lightcast-three'));   // npm install .../web/three

// The app's own static server (another origin than the lightcast server).
const types = { '.html': 'text/html', '.js': 'text/javascript', '.json': 'application/json' };
const statics = createServer((req, res) => {
  const path = normalize(decodeURIComponent(new URL(req.url, 'http://x').pathname)).replace(/^(\.\.[/\\])+/, '');
  const full = join(app, path.endsWith('/') ? `${path}index.html` : path);
  try {
    const body = readFileSync(full);
    res.writeHead(200, { 'content-type': types[extname(full)] ?? 'application/octet-stream' });
    res.end(body);
  } catch {
    res.writeHead(404);
    res.end();
  }
});
await new Promise((r) => statics.listen(0, '127.0.0.1', r));
const appOrigin = `http://127.0.0.1:${statics.address().port}`;
const server = await startServer(binary, ['--scene', 'builtin:cornell', '--lightmap', '128', '--voxels', '64', '--allow-origin', appOrigin]);
const browser = await launch({ width: 400, height: 300 });
const { page } = browser;
try {
  await page.goto(`${appOrigin}/?server=${encodeURIComponent(server.url)}`);
  await waitFor(page, () => window.app?.gi.stats().decoded >= 1, { what: 'a decoded frame in the doc\'s app', timeout: 90000 });
  const st = await page.evaluate(() => window.app.gi.stats());
  check(st.decoded >= 1 && st.lightmapSize === 128, `the doc's app decoded ${st.decoded} frame(s) of a ${st.lightmapSize}² lightmap from ${server.url}`);
  await new Promise((r) => setTimeout(r, 1000));
  // Render and read the picture back in the same task (no preserveDrawingBuffer in the doc's app).
  const mean = await page.evaluate(() => {
    const { renderer, scene, camera } = window.app;
    renderer.render(scene, camera);
    const gl = renderer.getContext(), w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const sum = [0, 0, 0];
    for (let i = 0; i < px.length; i += 4) for (let c = 0; c < 3; ++c) sum[c] += px[i + c];
    return sum.map((v) => v / (w * h));
  });
  check(Math.max(...mean) > 10, `the picture is lit (mean RGB ${mean.map((v) => v.toFixed(1)).join(', ')})`);
  const errors = browser.console.filter((m) => m.type === 'error');
  check(errors.length === 0, `no console errors (CORS, WebSocket origin)${errors.length ? ': ' + JSON.stringify(errors) : ''}`);
} catch (e) {
  console.log(`FAIL ${e.message}`);
  failures++;
} finally {
  await browser.close();
  await server.stop();
  statics.close();
  rmSync(app, { recursive: true, force: true });
}
console.log(failures ? `${failures} check(s) failed` : 'the docs/three.md walkthrough works');
process.exit(failures ? 1 : 0);
