// The lightcast page: loads the atlased scene, streams the lightmap over
// lightcast.v1, shades direct light locally plus the lightmap, and keeps
// drawing with the last lightmap while the connection is down.
//
// URL parameters (all optional): eye=x,y,z & target=x,y,z & fov=degrees (the
// camera; default the scene's first camera), size=WxH (fixed canvas size),
// hud=0, gi=0, exposure=EV, output=combined|direct|indirect, view=lightmap (the decoded frame; L toggles). window.lightcast is the page's API for tests and
// tools (status, sample, setCamera, benchmark, editLight, capture).
import { loadGltf } from './gltf.js';
import { Renderer } from './renderer.js';
import { LightmapStream } from '../three/stream.js';
import { CameraControls } from './controls.js';
import { Hud } from './hud.js';
import { cameraMessage, lightChangeMessage, statsMessage } from '../three/protocol.js';
import { quatFromBasis, vec3 } from './math.js';

const params = new URLSearchParams(location.search);
const numbers = (name) => params.get(name)?.split(',').map(Number);
const canvas = document.getElementById('view');
const hud = new Hud(document.getElementById('hud'));
if (params.get('hud') === '0') document.getElementById('hud').hidden = true;
const errors = [];
const report = (m) => { errors.push(m); hud.error(m); console.warn(`lightcast: ${m}`); };

// Native near/far fitting (engine/camera.cpp fit_clip_planes).
function fitClipPlanes(camera, bounds) {
  const centre = vec3.scale(vec3.add(bounds.min, bounds.max), 0.5);
  const r = Math.max(0.5 * vec3.length(vec3.sub(bounds.max, bounds.min)), 1e-6);
  const dist = vec3.length(vec3.sub(centre, camera.position));
  let near = camera.znear || 0, far = camera.zfar || 0;
  if (far <= near) far = dist + r * 1.05;
  far = Math.max(far, near * 2);
  near = Math.max(near, far * 1e-5);
  if (dist > r * 1.05) near = Math.max(near, (dist - r * 1.05) * 0.5);
  near = Math.min(near, far * 0.5);
  camera.znear = near;
  camera.zfar = far;
}

// A server path ("/scene/scene.gltf") under the server's root, the page's folder.
const serverUrl = (path) => new URL(path.replace(/^\/+/, ''), new URL('./', location.href));

function lookAtCamera(eye, target, yfov) {
  const forward = vec3.normalize(vec3.sub(target, eye));
  let up = [0, 1, 0];
  if (Math.abs(vec3.dot(up, forward)) > 0.999) up = [0, 0, -1];
  up = vec3.normalize(vec3.sub(up, vec3.scale(forward, vec3.dot(up, forward))));
  return { position: eye, forward, up, yfov, znear: 0, zfar: 0 };
}

function initialCamera(scene) {
  const fov = params.has('fov') ? (Number(params.get('fov')) * Math.PI) / 180 : null;
  let c;
  if (params.has('eye') && params.has('target')) c = lookAtCamera(numbers('eye'), numbers('target'), fov ?? (50 * Math.PI) / 180);
  else if (scene.cameras.length) c = { ...scene.cameras[0] };
  else {   // engine/camera.cpp framing_camera
    const b = scene.bounds, centre = vec3.scale(vec3.add(b.min, b.max), 0.5);
    const r = Math.max(0.5 * vec3.length(vec3.sub(b.max, b.min)), 1e-6), yfov = (50 * Math.PI) / 180;
    c = lookAtCamera(vec3.add(centre, vec3.scale(vec3.normalize([0, 0.35, 1]), r / Math.sin(yfov / 2))), centre, yfov);
  }
  if (fov) c.yfov = fov;
  fitClipPlanes(c, scene.bounds);
  return c;
}

async function main() {
  const gl = canvas.getContext('webgl2', { antialias: false, preserveDrawingBuffer: true });
  if (!gl) throw new Error('this browser has no WebGL2');
  if (typeof VideoDecoder === 'undefined') throw new Error('this browser has no WebCodecs VideoDecoder (a secure context, e.g. http://127.0.0.1, is needed)');
  const renderer = new Renderer(gl);
  await renderer.init();
  renderer.gi = params.get('gi') !== '0';
  renderer.exposure = Number(params.get('exposure') || 0);
  renderer.output = { combined: 0, direct: 1, indirect: 2 }[params.get('output') || 'combined'] ?? 0;

  let scene = null, sceneUrl = null, camera = null, controls = null, loading = null, server = null, lightmapSize = 0;
  // Paths relative to this page, so the server works behind a prefix
  // (nginx's /s/<name>/, docs/deploy.md): its root is the page's folder.
  const wsUrl = serverUrl('ws');
  wsUrl.protocol = location.protocol === 'https:' ? 'wss:' : 'ws:';
  const stream = new LightmapStream(wsUrl.href, {
    onHello: (hello) => {
      lightmapSize = hello.lightmap_size;
      if (hello.scene_url === sceneUrl) { sendCamera(true); return; }
      sceneUrl = hello.scene_url;
      loading = loadGltf(serverUrl(hello.scene_url).href).then((s) => {
        scene = s;
        renderer.setScene(s);
        camera = camera || initialCamera(s);
        controls = controls || new CameraControls(canvas, camera, renderer.radius);
        sendCamera(true);
      }).catch((e) => report(`scene ${hello.scene_url}: ${e.message}`));
    },
    onFrame: (frame, header, hello) => {
      renderer.setLightmapFrame(frame, hello.lightmap_size, [hello.tone_curve.exposure, hello.tone_curve.white],
                                hello.frame_layout);
    },
    onLights: (lights) => renderer.setLights(lights),
    onStats: (s) => { server = s; },
    onError: report,
  });

  let lastCameraTime = 0, frameInterval = 1 / 60;
  function sendCamera(force) {
    if (!camera) return;
    const now = performance.now() / 1000;
    if (!force && now - lastCameraTime < 1 / 120) return;
    lastCameraTime = now;
    stream.send(cameraMessage(camera, quatFromBasis(camera.forward, camera.up), canvas.width / canvas.height, now, frameInterval));
  }

  const fixed = params.get('size')?.split('x').map(Number);
  function resize() {
    const [w, h] = fixed || [Math.round(innerWidth * devicePixelRatio), Math.round(innerHeight * devicePixelRatio)];
    if (canvas.width !== w || canvas.height !== h) {
      canvas.width = w;
      canvas.height = h;
      if (fixed) { canvas.style.width = `${w / devicePixelRatio}px`; canvas.style.height = `${h / devicePixelRatio}px`; }
      sendCamera(true);
    }
  }

  // Frame times for the HUD and the benchmark.
  const frameTimes = [];
  let showLightmap = params.get('view') === 'lightmap';
  let last = performance.now(), hudAt = 0, statsAt = 0, fps = 0, bench = null;
  function drawFrame(now) {
    const dt = Math.min((now - last) / 1000, 0.25);
    last = now;
    frameTimes.push(now);
    while (frameTimes.length && frameTimes[0] < now - 1000) frameTimes.shift();
    fps = frameTimes.length;
    if (dt > 0) frameInterval = 0.9 * frameInterval + 0.1 * dt;
    resize();
    if (controls && controls.update(dt)) sendCamera(false);
    if (bench) bench.tick(now);
    if (showLightmap) renderer.drawLightmap(canvas.width, canvas.height);
    else if (camera) renderer.draw(camera, canvas.width, canvas.height);
    const ageMs = stream.lastFrameAt ? Math.max(performance.now() - stream.lastFrameAt, 0) : null;
    if (now - hudAt > 250) {
      hudAt = now;
      hud.update({ fps, width: canvas.width, height: canvas.height, mode: controls?.mode ?? '—', state: stream.state,
                   lightmapSize, ageMs, decoded: stream.decoded, dropped: stream.dropped, kbps: stream.bitrateKbps(), server, gi: renderer.gi });
    }
    if (now - statsAt > 1000) {
      statsAt = now;
      stream.send(statsMessage({ fps, decoded: stream.decoded, dropped: stream.dropped, ageMs: ageMs ?? 0 }));
    }
    requestAnimationFrame(drawFrame);
  }
  requestAnimationFrame(drawFrame);
  addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement) return;
    if (e.code === 'KeyG') renderer.gi = !renderer.gi;
    if (e.code === 'KeyL') showLightmap = !showLightmap;
  });

  // Authoring: change a light's intensity and position (needs the server's --token).
  const form = document.getElementById('author');
  form.addEventListener('submit', (e) => {
    e.preventDefault();
    const props = {};
    const intensity = form.intensity.value, position = form.position.value;
    if (intensity) props.intensity = Number(intensity);
    if (position) props.position = position.split(',').map(Number);
    stream.send(lightChangeMessage(form.token.value, Number(form.index.value || 0), props));
  });

  window.lightcast = {
    status: () => ({ state: stream.state, decoded: stream.decoded, dropped: stream.dropped, received: stream.received,
                     reconnects: stream.reconnects, lightmapSize, sceneLoaded: !!scene, errors: [...errors],
                     lastFrameAgeMs: stream.lastFrameAt ? performance.now() - stream.lastFrameAt : null, fps,
                     lights: renderer.lights.length, server }),
    // Mean RGB (0..255) of a canvas region given in [0,1] fractions, from the top left.
    sample(x0, y0, x1, y1) {
      if (camera) renderer.draw(camera, canvas.width, canvas.height);
      const W = canvas.width, H = canvas.height;
      const px = Math.floor(x0 * W), py = Math.floor((1 - y1) * H), w = Math.max(1, Math.floor((x1 - x0) * W)), h = Math.max(1, Math.floor((y1 - y0) * H));
      const data = new Uint8Array(w * h * 4);
      gl.readPixels(px, py, w, h, gl.RGBA, gl.UNSIGNED_BYTE, data);
      const sum = [0, 0, 0];
      for (let i = 0; i < data.length; i += 4) for (let c = 0; c < 3; ++c) sum[c] += data[i + c];
      return sum.map((s) => s / (w * h));
    },
    setCamera({ eye, target, fov }) {
      const c = lookAtCamera(eye, target, ((fov ?? 50) * Math.PI) / 180);
      if (scene) fitClipPlanes(c, scene.bounds);
      Object.assign(camera, c);
      if (controls) { controls.camera = camera; controls.setMode(controls.mode); }
      sendCamera(true);
    },
    setGi: (on) => { renderer.gi = !!on; },
    lightIntensities: () => renderer.lights.map((l) => l.intensity),
    editLight: (token, index, props) => stream.send(lightChangeMessage(token, index, props)),
    capture() {
      if (camera) renderer.draw(camera, canvas.width, canvas.height);
      return canvas.toDataURL('image/png');
    },
    // Frame time with lightmap sampling on and off, alternating every
    // `switchFrames` frames for `seconds`, in one run (software rendering:
    // only the ratio means something). A frame's time is the interval from
    // its animation callback to the next one.
    benchmark({ seconds = 10, switchFrames = 4 } = {}) {
      return new Promise((resolve) => {
        const start = performance.now(), times = { on: [], off: [] };
        let prev = null, frame = 0;
        const wasGi = renderer.gi;
        bench = {
          tick(now) {
            if (prev) times[prev.phase].push(now - prev.now);
            const phase = Math.floor(frame++ / switchFrames) % 2 === 0 ? 'on' : 'off';
            renderer.gi = phase === 'on';
            prev = { now, phase };
            if (now - start >= seconds * 1000) {
              bench = null;
              renderer.gi = wasGi;
              const mean = (a) => a.reduce((s, x) => s + x, 0) / Math.max(a.length, 1);
              const on = mean(times.on), off = mean(times.off);
              resolve({ frames_on: times.on.length, frames_off: times.off.length, gi_on_ms: on, gi_off_ms: off, ratio: on / off,
                        fps_on: 1000 / on, fps_off: 1000 / off, width: canvas.width, height: canvas.height, switch_frames: switchFrames });
            }
          },
        };
      });
    },
    ready: () => loading,
  };
}

main().catch((e) => {
  report(e.message);
  document.getElementById('fatal').textContent = `lightcast cannot start: ${e.message}`;
});
