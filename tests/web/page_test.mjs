// The browser test: headless Debian chromium (playwright-core) against a real
// `lightcast serve` on builtin:cornell. Checks that the page decodes lightmap
// frames, draws a non-blank picture, shows colour bleeding that came through
// the stream, follows a light edit, survives a server restart (keeps drawing,
// reconnects, decodes new frames) and logs no console errors. Also loads a
// small glTF with mirrored nodes through the page's own loader (web/js/gltf.js).
//   node tests/web/page_test.mjs build/bin/lightcast
import { launch, waitFor } from './browser.mjs';
import { startServer } from './server.mjs';
import { checkColourBleeding, checkLightEdit, checkNoErrors, checkRestart } from './client_checks.mjs';

const binary = process.argv[2];
if (!binary) { console.error('usage: node page_test.mjs path/to/lightcast'); process.exit(2); }
const serverArgs = ['--scene', 'builtin:cornell', '--lightmap', '128', '--voxels', '64', '--fps', '20', '--token', 'page-test'];
let failures = 0;
const check = (ok, what) => { console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); if (!ok) failures++; };

// One triangle, counter-clockwise about its +z normal, under three nodes:
// as is, mirrored in x (the loader must swap its winding back), mirrored in x
// and y (no net mirror: no swap). Each loaded mesh must stay counter-clockwise
// about its normal, or the page would cull its front face.
async function checkMirroredWinding(page) {
  const facing = await page.evaluate(async () => {
    const { loadGltf } = await import('./js/gltf.js');
    const bin = new ArrayBuffer(80);
    new Float32Array(bin, 0, 9).set([0, 0, 0, 1, 0, 0, 0, 1, 0]);
    new Float32Array(bin, 36, 9).set([0, 0, 1, 0, 0, 1, 0, 0, 1]);
    new Uint16Array(bin, 72, 3).set([0, 1, 2]);
    const b64 = btoa(String.fromCharCode(...new Uint8Array(bin)));
    const doc = {
      asset: { version: '2.0' },
      buffers: [{ uri: `data:application/octet-stream;base64,${b64}`, byteLength: 80 }],
      bufferViews: [{ buffer: 0, byteOffset: 0, byteLength: 36 }, { buffer: 0, byteOffset: 36, byteLength: 36 }, { buffer: 0, byteOffset: 72, byteLength: 6 }],
      accessors: [{ bufferView: 0, componentType: 5126, count: 3, type: 'VEC3' }, { bufferView: 1, componentType: 5126, count: 3, type: 'VEC3' },
        { bufferView: 2, componentType: 5123, count: 3, type: 'SCALAR' }],
      meshes: [{ primitives: [{ attributes: { POSITION: 0, NORMAL: 1, TEXCOORD_1: 0 }, indices: 2 }] }],
      nodes: [{ mesh: 0 }, { mesh: 0, scale: [-1, 1, 1] }, { mesh: 0, scale: [-1, -1, 1] }],
      scenes: [{ nodes: [0, 1, 2] }],
    };
    const gltf = await loadGltf(`data:model/gltf+json;base64,${btoa(JSON.stringify(doc))}`);
    return gltf.meshes.map(({ positions: p, normals: n, indices: i }) => {
      const v = (k) => [p[i[k] * 3], p[i[k] * 3 + 1], p[i[k] * 3 + 2]];
      const [a, b, c] = [v(0), v(1), v(2)];
      const e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]], e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
      const cross = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]];
      return cross[0] * n[0] + cross[1] * n[1] + cross[2] * n[2];
    });
  });
  check(facing.length === 3 && facing.every((f) => f > 0),
    `the page's glTF loader keeps triangles counter-clockwise about their normals under mirrored nodes (${facing.map((f) => f.toFixed(2)).join(', ')})`);
}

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

  await checkMirroredWinding(page);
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
