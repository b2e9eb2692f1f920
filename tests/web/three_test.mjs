// The three.js integration (web/three/, the example at /examples/three/) in
// headless Debian chromium against a real `lightcast serve` on builtin:cornell:
// it decodes the stream into three.js's light map, the server's light becomes
// a three.js light, colour bleeding comes through the stream, a light edit
// reaches it, the camera it sends makes the server send frames, and across a
// server restart it keeps drawing the last lightmap, reconnects and resyncs.
// (Its SSIM against the native client: `lightcast compare --client three`.)
//   node tests/web/three_test.mjs build/bin/lightcast
import { launch, waitFor } from './browser.mjs';
import { startServer } from './server.mjs';

const binary = process.argv[2];
if (!binary) { console.error('usage: node three_test.mjs path/to/lightcast'); process.exit(2); }
const serverArgs = ['--scene', 'builtin:cornell', '--lightmap', '128', '--voxels', '64', '--fps', '20', '--token', 'three-test'];
let failures = 0;
const check = (ok, what) => { console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); if (!ok) failures++; };
const redness = ([r, g]) => r / Math.max(g, 1);

let server = await startServer(binary, serverArgs);
const browser = await launch({ width: 400, height: 300 });
const { page } = browser;
try {
  await page.goto(`${server.url}examples/three/?size=320x240&hud=0`);
  await waitFor(page, () => window.lightcast?.status().decoded >= 1 && window.lightcast.status().sceneLoaded,
                { what: 'a decoded lightmap frame in three.js', timeout: 90000 });
  const st = await page.evaluate(() => window.lightcast.status());
  check(st.lightmapSize === 128 && st.layout === 'rgb_left_alpha_right', `decoded ${st.decoded} frame(s) of a ${st.lightmapSize}² ${st.layout} lightmap`);
  check(st.lights === 1, `the server's light is a three.js light (${st.lights})`);

  const whole = await page.evaluate(() => window.lightcast.sample(0, 0, 1, 1));
  check(Math.max(...whole) > 10, `canvas not blank (mean RGB ${whole.map((v) => v.toFixed(1)).join(', ')})`);
  const floor = async () => page.evaluate(() => [window.lightcast.sample(0.17, 0.9, 0.23, 0.96), window.lightcast.sample(0.77, 0.9, 0.83, 0.96)]);
  const [leftGi, rightGi] = await floor();
  await page.evaluate(() => window.lightcast.setGi(false));
  const [leftDirect, rightDirect] = await floor();
  await page.evaluate(() => window.lightcast.setGi(true));
  const added = (gi, direct) => gi.map((v, c) => Math.max(v - direct[c], 0));
  const addedLeft = added(leftGi, leftDirect), addedRight = added(rightGi, rightDirect);
  console.log(`of the light the streamed lightmap adds to the floor, red/green near the red wall ${redness(addedLeft).toFixed(3)}, near the green wall ${redness(addedRight).toFixed(3)}`);
  check(Math.max(...addedLeft) > 3 && Math.max(...addedRight) > 3, 'the streamed lightmap adds light in three.js');
  check(redness(addedLeft) > 1.2 * redness(addedRight), 'the light it adds is redder near the red wall (colour bleeding through the stream)');

  // A light edit: the new list becomes the three.js light, frames follow, the picture brightens.
  const before = await page.evaluate(() => ({ decoded: window.lightcast.status().decoded, mean: window.lightcast.sample(0, 0, 1, 1) }));
  await page.evaluate(() => window.lightcast.editLight('three-test', 0, { intensity: 40 }));
  await waitFor(page, () => window.lightcast.lightIntensities()[0] === 40, { what: 'the new light list' });
  await waitFor(page, (n) => window.lightcast.status().decoded > n, { what: 'frames after the light edit', arg: before.decoded });
  await new Promise((r) => setTimeout(r, 1500));
  const after = await page.evaluate(() => window.lightcast.sample(0, 0, 1, 1));
  check(after[0] > before.mean[0] * 1.2, `a brighter light brightens the three.js picture (mean red ${before.mean[0].toFixed(1)} -> ${after[0].toFixed(1)})`);

  // The camera it sends: a new viewpoint makes the server mark texels and send frames.
  const beforeMove = await page.evaluate(() => window.lightcast.status().decoded);
  await page.evaluate(() => window.lightcast.setCamera({ eye: [0.9, 1.6, 2.2], target: [-0.4, 0.4, -0.5], fov: 50 }));
  await waitFor(page, (n) => window.lightcast.status().decoded > n, { what: 'frames after the camera moved', arg: beforeMove }).catch(() => {});
  const afterMove = await page.evaluate(() => window.lightcast.status().decoded);
  check(afterMove > beforeMove, `the camera three.js renders with reaches the server (${afterMove - beforeMove} frame(s) followed a move)`);

  // Server restart: three.js keeps its last lightmap, reconnects, resyncs.
  const port = server.port, decodedBefore = (await page.evaluate(() => window.lightcast.status())).decoded;
  await server.stop();
  await waitFor(page, () => /reconnecting/.test(window.lightcast.status().state), { what: 'noticing the stall' });
  const stalled = await page.evaluate(() => window.lightcast.sample(0, 0, 1, 1));
  check(Math.max(...stalled) > 10, 'while the server is down three.js still draws (last lightmap)');
  server = await startServer(binary, serverArgs, { port });
  await waitFor(page, () => window.lightcast.status().reconnects >= 1 && /^connected/.test(window.lightcast.status().state), { what: 'reconnection', timeout: 60000 });
  await waitFor(page, (n) => window.lightcast.status().decoded > n, { what: 'frames after the restart', arg: decodedBefore, timeout: 60000 });
  const st2 = await page.evaluate(() => window.lightcast.status());
  check(st2.decoded > decodedBefore, `new frames after the restart (${st2.decoded} decoded, ${st2.reconnects} reconnect(s))`);

  const errors = browser.console.filter((m) => m.type === 'error' && !/WebSocket connection to .* failed: .*ERR_CONNECTION_REFUSED/.test(m.text));
  check(errors.length === 0, `no console errors${errors.length ? ': ' + JSON.stringify(errors) : ''}`);
  const pageErrors = (await page.evaluate(() => window.lightcast.status().errors)).filter((e) => !/closed|reconnect/.test(e));
  check(pageErrors.length === 0, `no integration errors${pageErrors.length ? ': ' + JSON.stringify(pageErrors) : ''}`);
} catch (e) {
  console.log(`FAIL ${e.message}`);
  failures++;
} finally {
  await browser.close();
  await server.stop();
}
console.log(failures ? `${failures} check(s) failed` : 'all three.js checks passed');
process.exit(failures ? 1 : 0);
