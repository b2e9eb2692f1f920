// Streamed global illumination for a three.js app: connects to a lightcast
// server, decodes its H.264 lightmap with WebCodecs into a texture updated in
// place, and makes the server's atlased meshes use it as their light map on
// TEXCOORD_1, with the stream's inverse tone curve and the specular part
// (material-patch.js). It sends the camera, keeps the last lightmap through
// stalls and reconnects (stream.js). docs/three.md shows the whole setup.
import { Box3, LinearFilter, Quaternion, Sphere, Vector3, VideoFrameTexture } from 'three';
import { LightmapStream } from './stream.js';
import { cameraMessage, lightChangeMessage, statsMessage } from './protocol.js';
import { GlslLibrary } from './glsl.js';
import { SHARED_GLSL, SOURCE_LINEAR, SOURCE_STREAM, patchMaterial } from './material-patch.js';
import { ServerLights } from './server-lights.js';

// The server's root as an http(s) URL, from whatever the caller gave:
// 'http://host:8080/', 'ws://host:8080/ws', '/s/cornell/' (relative to the page).
export function serverRoot(url) {
  const u = new URL(url, typeof location !== 'undefined' ? location.href : undefined);
  if (u.protocol === 'ws:' || u.protocol === 'wss:') {
    u.protocol = u.protocol === 'wss:' ? 'https:' : 'http:';
    u.pathname = u.pathname.replace(/ws$/, '');
  }
  if (!u.pathname.endsWith('/')) u.pathname += '/';
  u.search = '';
  u.hash = '';
  return u;
}

export class LightcastGI {
  // url: the server (see serverRoot); renderer: the app's WebGLRenderer (its
  // canvas gives the aspect ratio sent to the server). Options: lights: true
  // (make the server's lights three.js lights, gi.lights), shadowMapSize.
  constructor({ url, renderer, lights = true, shadowMapSize = 1024 } = {}) {
    if (!url) throw new Error('LightcastGI: { url } is required (the lightcast server, e.g. http://127.0.0.1:8080/)');
    if (typeof VideoDecoder === 'undefined')
      throw new Error('LightcastGI: this browser has no WebCodecs VideoDecoder (a secure context, e.g. https or http://127.0.0.1, is needed)');
    this.root = serverRoot(url);
    this.renderer = renderer;
    this.texture = new VideoFrameTexture();
    this.texture.flipY = false;             // glTF UVs: the frame's first row is v = 0
    this.texture.channel = 1;               // TEXCOORD_1 (three.js uv1)
    this.texture.minFilter = this.texture.magFilter = LinearFilter;
    this.texture.generateMipmaps = false;
    this.texture.name = 'lightcast lightmap';
    this.uniforms = {
      lc_tone: { value: [1, 64] },
      lc_lightmap_size: { value: 1 },
      lc_directional: { value: false },
      lc_source: { value: SOURCE_STREAM },
    };
    this.serverLights = lights ? new ServerLights({ shadowMapSize }) : null;
    this.lights = this.serverLights?.group ?? null;
    this.hello = null;
    this.server = null;       // the server's latest stats message
    this.errors = [];
    this.frame = null;        // the VideoFrame the texture shows (closed when replaced)
    this.framesShown = 0;
    this.listeners = { hello: [], frame: [], lights: [], error: [], state: [] };
    this.glsl = new GlslLibrary(new URL('shaders/', this.root));
    this.shared = Promise.all(SHARED_GLSL.map((p) => this.glsl.expand(p))).then((parts) => parts.join('\n'));
    this.shared.catch((e) => this.report(`shared GLSL: ${e.message}`));
    this.ready = new Promise((resolve) => { this.resolveReady = resolve; });
    this.lastCamera = null;
    this.lastCameraAt = 0;
    this.frameInterval = 1 / 60;
    this.lastUpdateAt = 0;
    this.updateTimes = [];
    this.statsAt = 0;
    const wsUrl = new URL('ws', this.root);
    wsUrl.protocol = this.root.protocol === 'https:' ? 'wss:' : 'ws:';
    this.stream = new LightmapStream(wsUrl.href, {
      onHello: (hello) => {
        this.hello = hello;
        this.uniforms.lc_lightmap_size.value = hello.lightmap_size;
        this.uniforms.lc_tone.value = [hello.tone_curve.exposure, hello.tone_curve.white];
        this.uniforms.lc_directional.value = hello.frame_layout === 'directional_l1';
        this.lastCamera = null;   // a new connection: send the camera again
        this.emit('hello', hello);
        this.resolveReady(hello);
      },
      onFrame: (frame) => {
        const previous = this.frame;
        this.frame = frame;
        this.texture.setFrame(frame);   // uploaded at the next render
        previous?.close();
        this.framesShown++;
        try {
          this.emit('frame', frame);
        } catch (e) {
          this.report(`a 'frame' listener threw: ${e.message}`);
        }
        return true;   // the texture owns the frame now, even if a listener threw
      },
      onLights: (list) => {
        this.serverLights?.set(list);
        this.emit('lights', list);
      },
      onStats: (s) => { this.server = s; },
      onError: (m) => this.report(m),
      onState: (s) => this.emit('state', s),
    });
  }

  on(event, fn) {
    this.listeners[event].push(fn);
    return this;
  }

  emit(event, value) {
    for (const fn of this.listeners[event]) fn(value);
  }

  report(message) {
    this.errors.push(message);
    if (this.errors.length > 50) this.errors.shift();
    console.warn(`lightcast: ${message}`);
    this.emit('error', message);
  }

  // The served, atlased glTF (load it with GLTFLoader).
  get sceneUrl() {
    return new URL((this.hello?.scene_url ?? '/scene/scene.gltf').replace(/^\/+/, ''), this.root).href;
  }

  // Makes every MeshStandardMaterial under `root` use the streamed lightmap,
  // keeps the glTF's sides (GLTFLoader culls single-sided materials' back
  // faces, as lightcast does; doubleSided: true draws every face), and (with lights) replaces the
  // glTF's own punctual lights by gi.lights fitted to the scene. Resolves once
  // the shared GLSL is loaded (materials compile with it).
  async apply(root, { doubleSided = false, shadows = true } = {}) {
    const shared = await this.shared;
    let patched = 0;
    const gltfLights = [];
    root.traverse((o) => {
      if (o.isLight && o !== this.lights && !this.lights?.children.includes(o)) gltfLights.push(o);
      if (!o.isMesh) return;
      if (shadows) o.castShadow = o.receiveShadow = true;
      for (const m of Array.isArray(o.material) ? o.material : [o.material]) {
        if (!o.geometry.getAttribute('uv1')) continue;   // not lit by the lightmap (no TEXCOORD_1)
        if (!patchMaterial(m, this.uniforms, shared)) continue;
        m.lightMap = this.texture;
        m.lightMapIntensity = 1;
        if (doubleSided) m.side = 2;   // THREE.DoubleSide
        m.shadowSide = 2;   // both faces cast shadows, as in lightcast's shadow maps (thin walls)
        patched++;
      }
    });
    if (this.serverLights) {
      for (const l of gltfLights) l.parent?.remove(l);
      const sphere = new Box3().setFromObject(root).getBoundingSphere(new Sphere());
      this.serverLights.setBounds(sphere.center, sphere.radius);
      if (this.lights.parent !== root) root.add(this.lights);
    }
    return patched;
  }

  // Call once per rendered frame with the camera you render with: sends it to
  // the server when it moved (the server computes what it will see) and
  // reports the frame rate every second.
  update(camera) {
    const now = performance.now() / 1000;
    if (this.lastUpdateAt) this.frameInterval = 0.9 * this.frameInterval + 0.1 * Math.min(now - this.lastUpdateAt, 0.25);
    this.lastUpdateAt = now;
    this.updateTimes.push(now);
    while (this.updateTimes.length && this.updateTimes[0] < now - 1) this.updateTimes.shift();
    camera.updateMatrixWorld();
    const position = camera.getWorldPosition(new Vector3());
    const q = camera.getWorldQuaternion(new Quaternion());
    const canvas = this.renderer?.domElement;
    const aspect = camera.aspect ?? (canvas ? canvas.width / Math.max(canvas.height, 1) : 1);
    const key = [position.x, position.y, position.z, q.x, q.y, q.z, q.w, camera.fov, aspect].join(',');
    if (key !== this.lastCamera && now - this.lastCameraAt >= 1 / 120 && this.stream.hello) {
      const msg = cameraMessage({ position: position.toArray(), yfov: ((camera.fov ?? 50) * Math.PI) / 180 },
                                [q.x, q.y, q.z, q.w], aspect, now, this.frameInterval);
      if (msg) {
        this.stream.send(msg);
        this.lastCamera = key;
        this.lastCameraAt = now;
      }
    }
    if (now - this.statsAt > 1) {
      this.statsAt = now;
      const s = this.stats();
      this.stream.send(statsMessage({ fps: s.fps, decoded: s.decoded, dropped: s.dropped, ageMs: s.lastFrameAgeMs ?? 0 }));
    }
  }

  // What the lightcast page's HUD shows.
  stats() {
    const st = this.stream;
    return {
      state: st.state, fps: this.updateTimes.length, decoded: st.decoded, dropped: st.dropped, received: st.received,
      reconnects: st.reconnects, kbps: st.bitrateKbps(), lightmapSize: this.hello?.lightmap_size ?? 0,
      layout: this.hello?.frame_layout ?? null,
      lastFrameAgeMs: st.lastFrameAt ? performance.now() - st.lastFrameAt : null, server: this.server,
      errors: [...this.errors],
    };
  }

  // Changes light `index` on the server (needs the server's --token): props
  // {intensity, position, direction, color, range, ...} as in docs/protocol.md.
  editLight(token, index, props) {
    this.stream.send(lightChangeMessage(token, index, props));
  }

  dispose() {
    this.stream.close();
    this.frame?.close();
    this.frame = null;
    this.texture.dispose();
  }
}

// A static lightmap (lightcast bake / the studio's --export lightmap.exr:
// linear RGB = irradiance / pi, A = specular for the export's eye) with the
// same shading as the stream. `texture`: from three's EXRLoader (or a
// TextureLoader PNG, whose colorSpace you set to SRGBColorSpace).
export async function applyStaticLightmap(root, texture, { serverShaders, doubleSided = false } = {}) {
  if (!serverShaders) throw new Error('applyStaticLightmap: { serverShaders } is required (a URL of lightcast\'s shaders/ folder)');
  const glsl = new GlslLibrary(serverShaders);
  const shared = (await Promise.all(SHARED_GLSL.map((p) => glsl.expand(p)))).join('\n');
  // The lightmap's first row is v = 0. An image (TextureLoader) keeps it on
  // top: no flip. EXRLoader's data texture stores rows bottom-up: flip back.
  texture.flipY = texture.isDataTexture === true;
  texture.channel = 1;
  texture.needsUpdate = true;
  const uniforms = { lc_tone: { value: [1, 1] }, lc_lightmap_size: { value: texture.image?.width ?? 1 },
                     lc_directional: { value: false }, lc_source: { value: SOURCE_LINEAR } };
  let patched = 0;
  root.traverse((o) => {
    if (!o.isMesh || !o.geometry.getAttribute('uv1')) return;
    o.castShadow = o.receiveShadow = true;
    for (const m of Array.isArray(o.material) ? o.material : [o.material]) {
      if (!patchMaterial(m, uniforms, shared)) continue;
      m.lightMap = texture;
      m.lightMapIntensity = 1;
      if (doubleSided) m.side = 2;
      m.shadowSide = 2;
      patched++;
    }
  });
  return patched;
}
