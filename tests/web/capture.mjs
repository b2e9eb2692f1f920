// Captures the page's frame for `lightcast compare` (and tools): opens URL in
// headless chromium, waits for a decoded lightmap and for the stream to fall
// quiet (the lightmap converged for this view), then writes the canvas as PNG.
//   node tests/web/capture.mjs URL OUT.png [URL2 OUT2.png ...] [--quiet-ms 1500] [--timeout-ms 120000]
//     several URL OUT pairs: the pages are open at once (one stream, many viewers)
//   node tests/web/capture.mjs URL --bench SECONDS [--no-quiet] OUT.json
//     frame time with lightmap sampling on and off, alternating, in one run;
//     --no-quiet starts right after the first decoded frame (paper exp. 1:
//     the seconds after connecting) instead of once the stream is quiet.
import { launch, waitFor } from './browser.mjs';
import { writeFileSync } from 'node:fs';

const args = process.argv.slice(2);
const flag = (name, fallback) => { const i = args.indexOf(name); return i >= 0 ? args[i + 1] : fallback; };
const valued = new Set(['--quiet-ms', '--timeout-ms', '--bench']);
const positional = args.filter((a, i) => !a.startsWith('--') && !(i > 0 && valued.has(args[i - 1])));
const noQuiet = args.includes('--no-quiet');
const bench = flag('--bench', null);
// URL OUT pairs: several pages open at once (tabs of one browser), each captured.
const pairs = [];
for (let i = 0; i + 1 < positional.length; i += 2) pairs.push({ url: positional[i], out: positional[i + 1] });
if (pairs.length === 0 || positional.length % 2 !== 0 || (bench && pairs.length !== 1)) {
  console.error('usage: node capture.mjs URL OUT.png [URL2 OUT2.png ...] [--quiet-ms MS] [--timeout-ms MS]\n' +
                '       node capture.mjs URL --bench SECONDS [--no-quiet] OUT.json');
  process.exit(2);
}
const quietMs = Number(flag('--quiet-ms', 1500)), timeout = Number(flag('--timeout-ms', 120000));
const size = new URL(pairs[0].url).searchParams.get('size')?.split('x').map(Number) || [640, 480];

const browser = await launch({ width: size[0], height: size[1] });
let code = 0;
try {
  const pages = [browser.page];
  while (pages.length < pairs.length) pages.push(await browser.newPage());
  await Promise.all(pages.map((page, i) => page.goto(pairs[i].url)));
  for (const page of pages)
    await waitFor(page, () => window.lightcast?.status().decoded >= 1 && window.lightcast.status().sceneLoaded, { timeout, what: 'a decoded lightmap frame' });
  // Quiet: the server says it is idle and has sent no frame the page has not
  // decoded, and no new frame came for quietMs (on every page).
  const start = Date.now();
  // A static lightmap (the three.js example's ?static=) has no stream to wait for.
  const isStatic = (await Promise.all(pages.map((page) => page.evaluate(() => window.lightcast.status().static === true)))).every(Boolean);
  for (; !noQuiet && !isStatic;) {
    const all = await Promise.all(pages.map((page) => page.evaluate(() => window.lightcast.status())));
    const quiet = all.every((s) => s.server && s.server.extra?.strategy === 'idle' && s.server.frames_sent === s.decoded &&
                                   s.lastFrameAgeMs !== null && s.lastFrameAgeMs >= quietMs);
    if (quiet) break;
    if (Date.now() - start > timeout) throw new Error('the stream never fell quiet');
    await new Promise((r) => setTimeout(r, 100));
  }
  if (bench) {
    const result = await browser.page.evaluate((s) => window.lightcast.benchmark({ seconds: s }), Number(bench));
    writeFileSync(pairs[0].out, JSON.stringify(result, null, 1) + '\n');
    console.log(JSON.stringify(result));
  } else {
    for (let i = 0; i < pages.length; ++i) {
      const dataUrl = await pages[i].evaluate(() => window.lightcast.capture());
      writeFileSync(pairs[i].out, Buffer.from(dataUrl.split(',')[1], 'base64'));
    }
  }
  const status = await Promise.all(pages.map((page) => page.evaluate(() => window.lightcast.status())));
  const errors = browser.console.filter((m) => m.type === 'error').map((m) => m.text);
  console.log(JSON.stringify({ status: status.length === 1 ? status[0] : status, console_errors: errors }));
} catch (e) {
  console.error(`capture: ${e.message}`);
  for (const m of browser.console.filter((m) => m.type === 'error')) console.error(`page console: ${m.text}`);
  code = 1;
} finally {
  await browser.close();
}
process.exit(code);
