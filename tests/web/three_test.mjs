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
import { checkColourBleeding, checkLightEdit, checkNoErrors, checkRestart } from './client_checks.mjs';

const binary = process.argv[2];
if (!binary) { console.error('usage: node three_test.mjs path/to/lightcast'); process.exit(2); }
const serverArgs = ['--scene', 'builtin:cornell', '--lightmap', '128', '--voxels', '64', '--fps', '20', '--token', 'three-test'];
let failures = 0;
const check = (ok, what) => { console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); if (!ok) failures++; };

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
  await checkColourBleeding(page, check);
  await checkLightEdit(page, 'three-test', check);

  // The camera it sends: a new viewpoint makes the server mark texels and send frames.
  const beforeMove = await page.evaluate(() => window.lightcast.status().decoded);
  await page.evaluate(() => window.lightcast.setCamera({ eye: [0.9, 1.6, 2.2], target: [-0.4, 0.4, -0.5], fov: 50 }));
  await waitFor(page, (n) => window.lightcast.status().decoded > n, { what: 'frames after the camera moved', arg: beforeMove }).catch(() => {});
  const afterMove = await page.evaluate(() => window.lightcast.status().decoded);
  check(afterMove > beforeMove, `the camera three.js renders with reaches the server (${afterMove - beforeMove} frame(s) followed a move)`);

  server = await checkRestart(page, server, binary, serverArgs, check);
  await checkNoErrors(browser, page, check);
} catch (e) {
  console.log(`FAIL ${e.message}`);
  failures++;
} finally {
  await browser.close();
  await server.stop();
}
console.log(failures ? `${failures} check(s) failed` : 'all three.js checks passed');
process.exit(failures ? 1 : 0);
