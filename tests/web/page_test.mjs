// The browser test: headless Debian chromium (playwright-core) against a real
// `lightcast serve` on builtin:cornell. Checks that the page decodes lightmap
// frames, draws a non-blank picture, shows colour bleeding that came through
// the stream, follows a light edit, survives a server restart (keeps drawing,
// reconnects, decodes new frames) and logs no console errors.
//   node tests/web/page_test.mjs build/bin/lightcast
import { launch, waitFor } from './browser.mjs';
import { startServer } from './server.mjs';

const binary = process.argv[2];
if (!binary) { console.error('usage: node page_test.mjs path/to/lightcast'); process.exit(2); }
const serverArgs = ['--scene', 'builtin:cornell', '--lightmap', '128', '--voxels', '64', '--fps', '20', '--token', 'page-test'];
let failures = 0;
const check = (ok, what) => { console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); if (!ok) failures++; };
const redness = ([r, g]) => r / Math.max(g, 1);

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

  // Floor strips next to the red (left) and green (right) walls, with and without the lightmap.
  const floor = async () => page.evaluate(() => [window.lightcast.sample(0.17, 0.9, 0.23, 0.96), window.lightcast.sample(0.77, 0.9, 0.83, 0.96)]);
  const [leftGi, rightGi] = await floor();
  await page.evaluate(() => window.lightcast.setGi(false));
  const [leftDirect, rightDirect] = await floor();
  await page.evaluate(() => window.lightcast.setGi(true));
  // What the lightmap added (display-encoded, so only its colour is compared).
  const added = (gi, direct) => gi.map((v, c) => Math.max(v - direct[c], 0));
  const addedLeft = added(leftGi, leftDirect), addedRight = added(rightGi, rightDirect);
  console.log(`floor red/green near the red wall: ${redness(leftGi).toFixed(3)}, near the green wall: ${redness(rightGi).toFixed(3)}; ` +
              `of the light the lightmap adds: ${redness(addedLeft).toFixed(3)} and ${redness(addedRight).toFixed(3)}`);
  check(redness(leftGi) > redness(rightGi), 'the floor near the red wall is redder than near the green wall');
  check(Math.max(...addedLeft) > 3 && Math.max(...addedRight) > 3, 'the streamed lightmap adds light to the floor');
  check(redness(addedLeft) > 1.2 * redness(addedRight), 'the light it adds is redder near the red wall (colour bleeding through the stream)');

  // A light edit through the authoring message: new light list, new frames, a brighter picture.
  const before = await page.evaluate(() => ({ decoded: window.lightcast.status().decoded, mean: window.lightcast.sample(0, 0, 1, 1) }));
  await page.evaluate(() => window.lightcast.editLight('page-test', 0, { intensity: 40 }));
  await waitFor(page, () => window.lightcast.lightIntensities()[0] === 40, { what: 'the new light list' });
  await waitFor(page, (n) => window.lightcast.status().decoded > n, { what: 'frames after the light edit', arg: before.decoded });
  await new Promise((r) => setTimeout(r, 1500));
  const after = await page.evaluate(() => window.lightcast.sample(0, 0, 1, 1));
  check(after[0] > before.mean[0] * 1.2, `a brighter light brightens the picture (mean red ${before.mean[0].toFixed(1)} -> ${after[0].toFixed(1)})`);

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

  // Server restart: the page keeps drawing the last lightmap, reconnects, resyncs.
  const port = server.port, decodedBefore = (await page.evaluate(() => window.lightcast.status())).decoded;
  await server.stop();
  await waitFor(page, () => /reconnecting/.test(window.lightcast.status().state), { what: 'the page noticing the stall' });
  const stalled = await page.evaluate(() => window.lightcast.sample(0, 0, 1, 1));
  check(Math.max(...stalled) > 10, 'while the server is down the page still draws (last lightmap)');
  server = await startServer(binary, serverArgs, { port });
  await waitFor(page, () => window.lightcast.status().reconnects >= 1 && /^connected/.test(window.lightcast.status().state), { what: 'reconnection', timeout: 60000 });
  await waitFor(page, (n) => window.lightcast.status().decoded > n, { what: 'frames after the restart', arg: decodedBefore, timeout: 60000 });
  const st2 = await page.evaluate(() => window.lightcast.status());
  check(st2.decoded > decodedBefore, `new frames after the restart (${st2.decoded} decoded, ${st2.reconnects} reconnect(s))`);

  // Chromium logs each refused reconnection attempt while the server is down: expected.
  const errors = browser.console.filter((m) => m.type === 'error' && !/WebSocket connection to .* failed: .*ERR_CONNECTION_REFUSED/.test(m.text));
  check(errors.length === 0, `no console errors${errors.length ? ': ' + JSON.stringify(errors) : ''}`);
  const pageErrors = (await page.evaluate(() => window.lightcast.status().errors)).filter((e) => !/closed|reconnect/.test(e));
  check(pageErrors.length === 0, `no page errors${pageErrors.length ? ': ' + JSON.stringify(pageErrors) : ''}`);
} catch (e) {
  console.log(`FAIL ${e.message}`);
  failures++;
} finally {
  await browser.close();
  await server.stop();
}
console.log(failures ? `${failures} check(s) failed` : 'all browser checks passed');
process.exit(failures ? 1 : 0);
