// Captures the page's frame for `lightcast compare` (and tools): opens URL in
// headless chromium, waits for a decoded lightmap and for the stream to fall
// quiet (the lightmap converged for this view), then writes the canvas as PNG.
//   node tests/web/capture.mjs URL OUT.png [--quiet-ms 1500] [--timeout-ms 120000]
//   node tests/web/capture.mjs URL --bench SECONDS [--no-quiet] OUT.json
//     frame time with lightmap sampling on and off, alternating, in one run;
//     --no-quiet starts right after the first decoded frame (paper exp. 1:
//     the seconds after connecting) instead of once the stream is quiet.
import { launch, waitFor } from './browser.mjs';
import { writeFileSync } from 'node:fs';

const [url, ...rest] = process.argv.slice(2);
const flag = (name, fallback) => { const i = rest.indexOf(name); return i >= 0 ? rest[i + 1] : fallback; };
const valued = new Set(['--quiet-ms', '--timeout-ms', '--bench']);
const out = rest.filter((a, i) => !a.startsWith('--') && !(i > 0 && valued.has(rest[i - 1])))[0];
const noQuiet = rest.includes('--no-quiet');
if (!url || !out) { console.error('usage: node capture.mjs URL OUT.png|OUT.json [--quiet-ms MS] [--timeout-ms MS] [--bench SECONDS]'); process.exit(2); }
const quietMs = Number(flag('--quiet-ms', 1500)), timeout = Number(flag('--timeout-ms', 120000)), bench = flag('--bench', null);
const size = new URL(url).searchParams.get('size')?.split('x').map(Number) || [640, 480];

const browser = await launch({ width: size[0], height: size[1] });
let code = 0;
try {
  await browser.page.goto(url);
  await waitFor(browser.page, () => window.lightcast?.status().decoded >= 1 && window.lightcast.status().sceneLoaded, { timeout, what: 'a decoded lightmap frame' });
  // Quiet: the server says it is idle and has sent no frame the page has not
  // decoded, and no new frame came for quietMs.
  const start = Date.now();
  for (; !noQuiet;) {
    const s = await browser.page.evaluate(() => window.lightcast.status());
    const serverDone = s.server && s.server.extra?.strategy === 'idle' && s.server.frames_sent === s.decoded;
    if (serverDone && s.lastFrameAgeMs !== null && s.lastFrameAgeMs >= quietMs) break;
    if (Date.now() - start > timeout) throw new Error('the stream never fell quiet');
    await new Promise((r) => setTimeout(r, 100));
  }
  if (bench) {
    const result = await browser.page.evaluate((s) => window.lightcast.benchmark({ seconds: s }), Number(bench));
    writeFileSync(out, JSON.stringify(result, null, 1) + '\n');
    console.log(JSON.stringify(result));
  } else {
    const dataUrl = await browser.page.evaluate(() => window.lightcast.capture());
    writeFileSync(out, Buffer.from(dataUrl.split(',')[1], 'base64'));
  }
  const status = await browser.page.evaluate(() => window.lightcast.status());
  const errors = browser.console.filter((m) => m.type === 'error').map((m) => m.text);
  console.log(JSON.stringify({ status, console_errors: errors }));
} catch (e) {
  console.error(`capture: ${e.message}`);
  code = 1;
} finally {
  await browser.close();
}
process.exit(code);
