// The browser test: headless Debian chromium (playwright-core) against a real
// `lightcast serve` on builtin:cornell. Checks that the page decodes lightmap
// frames, draws a non-blank picture, shows colour bleeding that came through
// the stream, follows a light edit, survives a server restart (keeps drawing,
// reconnects, decodes new frames) and logs no console errors.
//   node tests/web/page_test.mjs build/bin/lightcast
import { launch, waitFor } from './browser.mjs';
import { startServer } from './server.mjs';
import { checkColourBleeding, checkLightEdit, checkNoErrors, checkRestart } from './client_checks.mjs';

const binary = process.argv[2];
if (!binary) { console.error('usage: node page_test.mjs path/to/lightcast'); process.exit(2); }
const serverArgs = ['--scene', 'builtin:cornell', '--lightmap', '128', '--voxels', '64', '--fps', '20', '--token', 'page-test'];
let failures = 0;
const check = (ok, what) => { console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); if (!ok) failures++; };

let server = await startServer(binary, serverArgs);
const browser = await launch({ width: 400, height: 300 });
const { page } = browser;
try {
  await page.goto(`${server.url}?size=320x240`);
  await waitFor(page, () => window.lightcast?.status().decoded >= 1 && window.lightcast.status().sceneLoaded, { what: 'a decoded lightmap frame', timeout: 90000 });
  const st = await page.evaluate(() => window.lightcast.status());
  check(st.decoded >= 1 && st.lightmapSize === 128, `decoded ${st.decoded} lightmap frame(s) of a ${st.lightmapSize}² lightmap`);

  const whole = await page.evaluate(() => window.lightcast.sample(0, 0, 1, 1));
  check(Math.max(...whole) > 10, `canvas not blank (mean RGB ${whole.map((v) => v.toFixed(1)).join(', ')})`);

  await checkColourBleeding(page, check);
  await checkLightEdit(page, 'page-test', check);

  // Moving the camera (a mouse drag orbits): the page sends its pose, the
  // server marks what became visible and frames with marked texels follow.
  const beforeDrag = await page.evaluate(() => ({ decoded: window.lightcast.status().decoded, picture: window.lightcast.sample(0, 0, 1, 1) }));
  const box = await page.locator('#view').boundingBox();
  const [x0, y0] = [box.x + box.width * 0.9, box.y + box.height * 0.9];   // below the HUD
  await page.mouse.move(x0, y0);
  await page.mouse.down();
  for (let i = 1; i <= 8; ++i) { await page.mouse.move(x0 - i * 12, y0 - i * 2); await new Promise((r) => setTimeout(r, 50)); }
  await page.mouse.up();
  await waitFor(page, (n) => window.lightcast.status().decoded > n, { what: 'frames after the camera moved', arg: beforeDrag.decoded });
  const afterDrag = await page.evaluate(() => window.lightcast.sample(0, 0, 1, 1));
  const moved = afterDrag.some((v, c) => Math.abs(v - beforeDrag.picture[c]) > 0.5);
  check(moved, `dragging orbits the camera and new lightmap frames follow (${(await page.evaluate(() => window.lightcast.status().decoded)) - beforeDrag.decoded} more decoded)`);

  server = await checkRestart(page, server, binary, serverArgs, check);
  await checkNoErrors(browser, page, check);
} catch (e) {
  console.log(`FAIL ${e.message}`);
  failures++;
} finally {
  await browser.close();
  await server.stop();
}
console.log(failures ? `${failures} check(s) failed` : 'all browser checks passed');
process.exit(failures ? 1 : 0);
