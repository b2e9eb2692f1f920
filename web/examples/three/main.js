// A three.js app with lightcast's streamed GI: GLTFLoader loads the served,
// atlased scene, OrbitControls move the camera, LightcastGI streams the
// lightmap and the server's lights. URL parameters (all optional):
// eye=x,y,z & target=x,y,z & fov=degrees, size=WxH, hud=0, exposure=EV,
// output=combined|direct,
// server=URL (default: the lightcast server that serves this page),
// static=URL (a folder from `lightcast-studio --export`: its scene.gltf and
// lightmap.exr, no server stream). window.lightcast is the same test API as
// the lightcast page's (status, capture, setCamera, editLight).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { EXRLoader } from 'three/addons/loaders/EXRLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { LightcastGI, ServerLights, applyStaticLightmap, lightsFromObjects, serverRoot } from 'lightcast-three';

const params = new URLSearchParams(location.search);
const numbers = (name) => params.get(name)?.split(',').map(Number);
const hud = document.getElementById('hud');
if (params.get('hud') === '0') hud.hidden = true;
const errors = [];
const report = (m) => { errors.push(m); console.warn(`lightcast: ${m}`); };

const canvas = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true });
renderer.setClearColor(0x000000, 1);
renderer.shadowMap.enabled = true;
renderer.shadowMap.type = THREE.PCFShadowMap;
const ev = Number(params.get('exposure') || 0);
if (ev !== 0) {   // lightcast's exposure: a plain scale before the sRGB encoding
  renderer.toneMapping = THREE.LinearToneMapping;
  renderer.toneMappingExposure = 2 ** ev;
}
const fixed = params.get('size')?.split('x').map(Number);
const scene = new THREE.Scene();
const camera = new THREE.PerspectiveCamera(50, 1, 0.01, 100);
let controls = null, sceneLoaded = false, gi = null, staticLights = null;

function resize() {
  const [w, h] = fixed || [innerWidth, innerHeight];
  renderer.setPixelRatio(fixed ? 1 : devicePixelRatio);
  if (canvas.width !== w || canvas.height !== h) {
    renderer.setSize(w, h, !fixed);
    if (fixed) { canvas.style.width = `${w / devicePixelRatio}px`; canvas.style.height = `${h / devicePixelRatio}px`; }
  }
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}

// The camera of the URL, else the glTF's first, else a framing view (as the
// lightcast page chooses it); near/far fitted to the scene.
function placeCamera(root, gltfCameras) {
  const sphere = new THREE.Box3().setFromObject(root).getBoundingSphere(new THREE.Sphere());
  const r = Math.max(sphere.radius, 1e-6);
  let eye, target, fov = params.has('fov') ? Number(params.get('fov')) : null;
  if (params.has('eye') && params.has('target')) {
    eye = new THREE.Vector3(...numbers('eye'));
    target = new THREE.Vector3(...numbers('target'));
  } else if (gltfCameras.length) {
    const c = gltfCameras[0];
    eye = c.getWorldPosition(new THREE.Vector3());
    target = eye.clone().add(c.getWorldDirection(new THREE.Vector3()).multiplyScalar(r));
    fov = fov ?? c.fov;
  } else {
    fov = fov ?? 50;
    target = sphere.center.clone();
    eye = target.clone().add(new THREE.Vector3(0, 0.35, 1).normalize().multiplyScalar(r / Math.sin((fov * Math.PI) / 360)));
  }
  setCamera(eye, target, fov ?? 50, sphere);
}

function setCamera(eye, target, fov, sphere) {
  camera.position.copy(eye);
  camera.fov = fov;
  const up = Math.abs(target.clone().sub(eye).normalize().y) > 0.999 ? new THREE.Vector3(0, 0, -1) : new THREE.Vector3(0, 1, 0);
  camera.up.copy(up);
  camera.lookAt(target);
  const dist = sphere.center.distanceTo(eye), r = sphere.radius;
  camera.far = dist + r * 1.05;
  camera.near = Math.max(camera.far * 1e-5, dist > r * 1.05 ? (dist - r * 1.05) * 0.5 : 0);
  camera.near = Math.min(Math.max(camera.near, camera.far * 1e-5), camera.far * 0.5);
  camera.updateProjectionMatrix();
  if (controls) { controls.target.copy(target); controls.update(); }
}

function setLightMapIntensity(root, k) {
  root.traverse((o) => { if (o.isMesh && o.material.lightMap) o.material.lightMapIntensity = k; });
}

async function startStream() {
  gi = new LightcastGI({ url: params.get('server') || '../../', renderer });
  gi.on('error', report);
  await gi.ready;
  const gltf = await new GLTFLoader().loadAsync(gi.sceneUrl);
  scene.add(gltf.scene);
  await gi.apply(gltf.scene);
  if (params.get('output') === 'direct') setLightMapIntensity(gltf.scene, 0);   // direct light alone
  placeCamera(gltf.scene, gltf.cameras);
}

async function startStatic(folder) {
  const base = new URL(folder.endsWith('/') ? folder : `${folder}/`, location.href);
  const [gltf, lightmap] = await Promise.all([new GLTFLoader().loadAsync(new URL('scene.gltf', base).href),
                                              new EXRLoader().loadAsync(new URL('lightmap.exr', base).href)]);
  scene.add(gltf.scene);
  await applyStaticLightmap(gltf.scene, lightmap, { serverShaders: new URL('shaders/', serverRoot('../../')) });
  // The glTF's own lights, fitted and shadowed as the server's lights are.
  staticLights = new ServerLights();
  const list = lightsFromObjects(gltf.scene);
  const sphere = new THREE.Box3().setFromObject(gltf.scene).getBoundingSphere(new THREE.Sphere());
  staticLights.setBounds(sphere.center, sphere.radius);
  staticLights.set(list);
  gltf.scene.add(staticLights.group);
  placeCamera(gltf.scene, gltf.cameras);
}

function draw() {
  resize();
  controls?.update();
  gi?.update(camera);
  renderer.render(scene, camera);
}

let hudAt = 0;
function loop(now) {
  draw();
  if (now - hudAt > 250 && !hud.hidden) {
    hudAt = now;
    const s = gi?.stats();
    hud.textContent = s
      ? `three.js r${THREE.REVISION} + lightcast  ${s.fps} fps  ${canvas.width}x${canvas.height}\n` +
        `stream: ${s.state}\nlightmap ${s.lightmapSize}² (${s.layout}), decoded ${s.decoded}, dropped ${s.dropped}, ` +
        `${s.kbps.toFixed(0)} kbit/s, last frame ${s.lastFrameAgeMs === null ? '—' : `${(s.lastFrameAgeMs / 1000).toFixed(1)} s`} ago\n` +
        (s.server ? `server: ${s.server.extra?.strategy ?? ''}, ${s.server.marked_texels ?? 0} texels marked, ${s.server.clients} client(s)\n` : '') +
        errors.slice(-3).join('\n')
      : `three.js r${THREE.REVISION}, static lightmap from ${params.get('static')}\n${errors.slice(-3).join('\n')}`;
  }
  requestAnimationFrame(loop);
}

const started = (params.has('static') ? startStatic(params.get('static')) : startStream()).then(() => {
  sceneLoaded = true;
  // (OrbitControls turns the camera to its target on construction: take the view's first.)
  const sphere = new THREE.Box3().setFromObject(scene).getBoundingSphere(new THREE.Sphere());
  const target = camera.position.clone().addScaledVector(camera.getWorldDirection(new THREE.Vector3()),
                                                         Math.max(sphere.center.distanceTo(camera.position), 1e-3));
  controls = new OrbitControls(camera, canvas);
  controls.target.copy(target);
  controls.update();
});
started.catch((e) => {
  report(e.message);
  document.getElementById('fatal').textContent = `cannot start: ${e.message}`;
});
requestAnimationFrame(loop);

window.lightcast = {
  // Static mode: `static` is true and nothing streams (decoded 1 once loaded).
  status() {
    const s = gi?.stats();
    return { ...(s ?? { state: 'static', decoded: sceneLoaded ? 1 : 0, dropped: 0, server: null, lastFrameAgeMs: null }),
             static: !gi, sceneLoaded, errors: [...errors, ...(s?.errors ?? [])], lights: (gi?.serverLights ?? staticLights)?.list.length ?? 0 };
  },
  capture() {
    draw();
    return canvas.toDataURL('image/png');
  },
  // Mean RGB (0..255) of a canvas region given in [0,1] fractions, from the top left.
  sample(x0, y0, x1, y1) {
    draw();
    const gl = renderer.getContext(), W = canvas.width, H = canvas.height;
    const px = Math.floor(x0 * W), py = Math.floor((1 - y1) * H), w = Math.max(1, Math.floor((x1 - x0) * W)), h = Math.max(1, Math.floor((y1 - y0) * H));
    const data = new Uint8Array(w * h * 4);
    gl.readPixels(px, py, w, h, gl.RGBA, gl.UNSIGNED_BYTE, data);
    const sum = [0, 0, 0];
    for (let i = 0; i < data.length; i += 4) for (let c = 0; c < 3; ++c) sum[c] += data[i + c];
    return sum.map((v) => v / (w * h));
  },
  setGi: (on) => setLightMapIntensity(scene, on ? 1 : 0),
  setCamera({ eye, target, fov }) {
    const sphere = new THREE.Box3().setFromObject(scene).getBoundingSphere(new THREE.Sphere());
    setCamera(new THREE.Vector3(...eye), new THREE.Vector3(...target), fov ?? 50, sphere);
  },
  lightIntensities: () => (gi?.serverLights?.list ?? []).map((l) => l.intensity),
  editLight: (token, index, props) => gi?.editLight(token, index, props),
  ready: () => started,
};
