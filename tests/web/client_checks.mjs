// Checks that every web client passes (the lightcast page and the three.js
// example: both expose window.lightcast with status, sample, setGi,
// editLight, lightIntensities), shared by page_test.mjs and three_test.mjs.
import { waitFor } from './browser.mjs';
import { startServer } from './server.mjs';

const redness = ([r, g]) => r / Math.max(g, 1);

// Floor strips next to the red (left) and green (right) walls of builtin:cornell,
// with and without the lightmap: the light it adds is redder near the red wall.
export async function checkColourBleeding(page, check) {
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
}

// A light edit through the authoring message: new light list, new frames, a brighter picture.
export async function checkLightEdit(page, token, check) {
  const before = await page.evaluate(() => ({ decoded: window.lightcast.status().decoded, mean: window.lightcast.sample(0, 0, 1, 1) }));
  await page.evaluate((t) => window.lightcast.editLight(t, 0, { intensity: 40 }), token);
  await waitFor(page, () => window.lightcast.lightIntensities()[0] === 40, { what: 'the new light list' });
  await waitFor(page, (n) => window.lightcast.status().decoded > n, { what: 'frames after the light edit', arg: before.decoded });
  await new Promise((r) => setTimeout(r, 1500));
  const after = await page.evaluate(() => window.lightcast.sample(0, 0, 1, 1));
  check(after[0] > before.mean[0] * 1.2, `a brighter light brightens the picture (mean red ${before.mean[0].toFixed(1)} -> ${after[0].toFixed(1)})`);
}

// Server restart: the client keeps drawing the last lightmap, reconnects,
// resyncs. Returns the new server.
export async function checkRestart(page, server, binary, serverArgs, check) {
  const port = server.port, decodedBefore = (await page.evaluate(() => window.lightcast.status())).decoded;
  await server.stop();
  await waitFor(page, () => /reconnecting/.test(window.lightcast.status().state), { what: 'the client noticing the stall' });
  const stalled = await page.evaluate(() => window.lightcast.sample(0, 0, 1, 1));
  check(Math.max(...stalled) > 10, 'while the server is down the client still draws (last lightmap)');
  const restarted = await startServer(binary, serverArgs, { port });
  await waitFor(page, () => window.lightcast.status().reconnects >= 1 && /^connected/.test(window.lightcast.status().state), { what: 'reconnection', timeout: 60000 });
  await waitFor(page, (n) => window.lightcast.status().decoded > n, { what: 'frames after the restart', arg: decodedBefore, timeout: 60000 });
  const st = await page.evaluate(() => window.lightcast.status());
  check(st.decoded > decodedBefore, `new frames after the restart (${st.decoded} decoded, ${st.reconnects} reconnect(s))`);
  return restarted;
}

// No console errors (Chromium logs each refused reconnection while the server
// is down: expected) and no errors the client reported.
export async function checkNoErrors(browser, page, check) {
  const errors = browser.console.filter((m) => m.type === 'error' && !/WebSocket connection to .* failed: .*ERR_CONNECTION_REFUSED/.test(m.text));
  check(errors.length === 0, `no console errors${errors.length ? ': ' + JSON.stringify(errors) : ''}`);
  const clientErrors = (await page.evaluate(() => window.lightcast.status().errors)).filter((e) => !/closed|reconnect/.test(e));
  check(clientErrors.length === 0, `no client errors${clientErrors.length ? ': ' + JSON.stringify(clientErrors) : ''}`);
}
