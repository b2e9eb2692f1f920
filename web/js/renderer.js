// WebGL2 renderer of the page: the native forward pass's direct light with
// shadow maps computed here (engine/shadow_maps.cpp, same fitting), plus the
// streamed lightmap. Shaders come from the server's /shaders/ (shaders/web/
// and shaders/common/).
import { createProgram } from './shaders.js';
import { anyPerpendicular, lookAt, multiply, ortho, perspective, vec3 } from './math.js';

const MAX_LIGHTS = 16, CUBE_SHADOWS = 2, LIGHT_BYTES = 144;
const TYPE_CODE = { directional: 0, point: 1, spot: 2 };
const UNIT = { base: 0, lightmap: 1, shadow2d: 2, cube0: 3, cube1: 4 };

export class Renderer {
  constructor(gl, shadowResolution = 1024) {
    this.gl = gl;
    this.shadowResolution = shadowResolution;
    this.gi = true;
    this.exposure = 0;
    this.output = 0;
    this.lightmapSize = 0;
    this.tone = [1, 64];
    this.directional = false;
    this.lights = [];
  }

  async init() {
    const gl = this.gl;
    this.forward = await createProgram(gl, 'web/mesh.vert', 'web/forward.frag');
    this.depth = await createProgram(gl, 'web/mesh.vert', 'web/shadow_depth.frag');
    this.lightmapView = await createProgram(gl, 'web/fullscreen.vert', 'web/lightmap_view.frag');
    this.emptyVao = gl.createVertexArray();
    this.lightBuffer = gl.createBuffer();
    gl.bindBuffer(gl.UNIFORM_BUFFER, this.lightBuffer);
    gl.bufferData(gl.UNIFORM_BUFFER, 16 + MAX_LIGHTS * LIGHT_BYTES, gl.DYNAMIC_DRAW);
    gl.uniformBlockBinding(this.forward.program, gl.getUniformBlockIndex(this.forward.program, 'LightBlock'), 0);
    this.white = this.texture2d(1, 1, new Uint8Array([255, 255, 255, 255]));
    this.lightmap = this.texture2d(1, 1, new Uint8Array([0, 0, 0, 255]));
    this.fbo = gl.createFramebuffer();
    this.shadow2d = null;
    this.cubes = [this.depthCube(1), this.depthCube(1)];
    this.allocateShadows(1);
  }

  texture2d(w, h, pixels, srgb = false) {
    const gl = this.gl, t = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, t);
    if (pixels instanceof Uint8Array) gl.texImage2D(gl.TEXTURE_2D, 0, srgb ? gl.SRGB8_ALPHA8 : gl.RGBA8, w, h, 0, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
    else gl.texImage2D(gl.TEXTURE_2D, 0, srgb ? gl.SRGB8_ALPHA8 : gl.RGBA8, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    return t;
  }

  shadowParams(target) {
    const gl = this.gl;
    gl.texParameteri(target, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
    gl.texParameteri(target, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    gl.texParameteri(target, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
    gl.texParameteri(target, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    gl.texParameteri(target, gl.TEXTURE_COMPARE_MODE, gl.COMPARE_REF_TO_TEXTURE);
    gl.texParameteri(target, gl.TEXTURE_COMPARE_FUNC, gl.LEQUAL);
  }

  depthCube(size) {
    const gl = this.gl, t = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_CUBE_MAP, t);
    gl.texStorage2D(gl.TEXTURE_CUBE_MAP, 1, gl.DEPTH_COMPONENT32F, size, size);
    this.shadowParams(gl.TEXTURE_CUBE_MAP);
    return t;
  }

  allocateShadows(layers) {
    const gl = this.gl;
    if (this.shadow2d && this.shadowLayers === layers) return;
    if (this.shadow2d) gl.deleteTexture(this.shadow2d);
    this.shadow2d = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D_ARRAY, this.shadow2d);
    gl.texStorage3D(gl.TEXTURE_2D_ARRAY, 1, gl.DEPTH_COMPONENT32F, this.shadowResolution, this.shadowResolution, layers);
    this.shadowParams(gl.TEXTURE_2D_ARRAY);
    this.shadowLayers = layers;
  }

  // Uploads the scene from loadGltf().
  setScene(scene) {
    const gl = this.gl;
    this.scene = scene;
    this.textures = scene.images.map((img) => {
      if (!img) return null;
      const t = this.texture2d(img.width, img.height, img, true);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR_MIPMAP_LINEAR);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.REPEAT);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.REPEAT);
      gl.generateMipmap(gl.TEXTURE_2D);
      return t;
    });
    this.draws = scene.meshes.map((m) => {
      const vao = gl.createVertexArray();
      gl.bindVertexArray(vao);
      [[m.positions, 3], [m.normals, 3], [m.uv0, 2], [m.uv1, 2]].forEach(([data, n], i) => {
        const b = gl.createBuffer();
        gl.bindBuffer(gl.ARRAY_BUFFER, b);
        gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
        gl.enableVertexAttribArray(i);
        gl.vertexAttribPointer(i, n, gl.FLOAT, false, 0, 0);
      });
      const ib = gl.createBuffer();
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ib);
      gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, m.indices, gl.STATIC_DRAW);
      gl.bindVertexArray(null);
      return { vao, count: m.indices.length, material: scene.materials[m.material], lit: m.hasLightmap };
    });
    const b = scene.bounds;
    this.center = vec3.scale(vec3.add(b.min, b.max), 0.5);
    this.radius = Math.max(0.5 * vec3.length(vec3.sub(b.max, b.min)), 1e-6);
    this.setLights(this.lights.length ? this.lights : scene.lights);
  }

  // `lights`: the protocol's light list ({kind, position, direction, color,
  // intensity, range, inner_cone_deg, outer_cone_deg}). Re-renders the shadows.
  setLights(lights) {
    this.lights = lights.slice(0, MAX_LIGHTS);
    if (this.scene) this.renderShadows();
  }

  // `layout`: the hello's frame_layout (rgb_left_alpha_right, or
  // directional_l1: the specular part is evaluated here for this eye).
  setLightmapFrame(frame, lightmapSize, tone, layout = 'rgb_left_alpha_right') {
    const gl = this.gl;
    gl.bindTexture(gl.TEXTURE_2D, this.lightmap);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, gl.RGBA, gl.UNSIGNED_BYTE, frame);
    this.lightmapSize = lightmapSize;
    this.tone = tone;
    this.directional = layout === 'directional_l1';
  }

  bindMaterial(program, m) {
    const gl = this.gl;
    gl.uniform4fv(program.loc('u_base_color'), m.baseColor);
    gl.uniform1i(program.loc('u_alpha_mask'), m.alphaMask ? 1 : 0);
    gl.uniform1f(program.loc('u_alpha_cutoff'), m.alphaCutoff);
    gl.activeTexture(gl.TEXTURE0 + UNIT.base);
    gl.bindTexture(gl.TEXTURE_2D, (m.image >= 0 && this.textures[m.image]) || this.white);
    gl.uniform1i(program.loc('u_base_color_tex'), UNIT.base);
  }

  renderShadows() {
    const gl = this.gl, res = this.shadowResolution, centre = this.center, radius = this.radius;
    const n2d = this.lights.filter((l) => l.kind !== 'point').length;
    this.allocateShadows(Math.max(n2d, 1));
    this.shadowInfo = [];
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.fbo);
    gl.drawBuffers([gl.NONE]);
    gl.readBuffer(gl.NONE);
    gl.viewport(0, 0, res, res);
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(gl.LESS);
    gl.depthMask(true);
    gl.disable(gl.CULL_FACE);
    gl.enable(gl.POLYGON_OFFSET_FILL);
    gl.polygonOffset(1.5, 2.0);
    this.depth.use();
    let next2d = 0, nextCube = 0;
    const draw = (viewProj, linear, position, far) => {
      gl.clear(gl.DEPTH_BUFFER_BIT);
      gl.uniformMatrix4fv(this.depth.loc('u_view_proj'), false, viewProj);
      gl.uniform1i(this.depth.loc('u_linear_depth'), linear ? 1 : 0);
      gl.uniform3fv(this.depth.loc('u_light_position'), position);
      gl.uniform1f(this.depth.loc('u_far'), far);
      for (const d of this.draws) {
        this.bindMaterial(this.depth, d.material);
        gl.bindVertexArray(d.vao);
        gl.drawElements(gl.TRIANGLES, d.count, gl.UNSIGNED_INT, 0);
      }
    };
    for (const l of this.lights) {
      const dir = vec3.normalize(l.direction);
      const s = { layer: -1, far: 1, texel: 0, matrix: new Float32Array(16) };
      if (l.kind === 'directional') {
        const eye = vec3.sub(centre, vec3.scale(dir, radius * 2));
        s.matrix = multiply(ortho(-radius, radius, -radius, radius, radius * 0.5, radius * 3.5), lookAt(eye, centre, anyPerpendicular(dir)));
        s.texel = (2 * radius) / res;
        s.layer = next2d++;
        gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, this.shadow2d, 0, s.layer);
        draw(s.matrix, false, eye, 1);
      } else if (l.kind === 'spot') {
        const dist = vec3.length(vec3.sub(centre, l.position)) + radius;
        const near = Math.max(dist * 1e-4, 1e-6);
        const fov = Math.min(2 * (l.outer_cone_deg * Math.PI / 180) + 0.05, (170 * Math.PI) / 180);
        s.matrix = multiply(perspective(fov, 1, near, dist), lookAt(l.position, vec3.add(l.position, dir), anyPerpendicular(dir)));
        s.texel = (2 * Math.tan(fov / 2)) / res;
        s.layer = next2d++;
        gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, this.shadow2d, 0, s.layer);
        draw(s.matrix, false, l.position, 1);
      } else if (nextCube < CUBE_SHADOWS) {
        const far = vec3.length(vec3.sub(centre, l.position)) + radius;
        const proj = perspective(Math.PI / 2, 1, Math.max(far * 1e-4, 1e-6), far);
        const dirs = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]];
        const ups = [[0, -1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1], [0, -1, 0], [0, -1, 0]];
        s.layer = nextCube++;
        s.far = far;
        s.texel = 2 / res;
        if (this.cubeSize !== res) {
          this.cubes.forEach((t) => gl.deleteTexture(t));
          this.cubes = [this.depthCube(res), this.depthCube(res)];
          this.cubeSize = res;
        }
        for (let f = 0; f < 6; ++f) {
          gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.TEXTURE_CUBE_MAP_POSITIVE_X + f, this.cubes[s.layer], 0);
          draw(multiply(proj, lookAt(l.position, vec3.add(l.position, dirs[f]), ups[f])), true, l.position, far);
        }
      }
      this.shadowInfo.push(s);
    }
    gl.disable(gl.POLYGON_OFFSET_FILL);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.bindVertexArray(null);
    this.uploadLights();
  }

  // The std140 LightBlock of shaders/common/punctual_light.glsl.
  uploadLights() {
    const gl = this.gl;
    const data = new ArrayBuffer(16 + MAX_LIGHTS * LIGHT_BYTES);
    new Int32Array(data, 0, 4).set([this.lights.length, 0, 0, 0]);
    this.lights.forEach((l, i) => {
      const f = new Float32Array(data, 16 + i * LIGHT_BYTES, LIGHT_BYTES / 4);
      const s = this.shadowInfo[i];
      const cosOuter = Math.cos((l.outer_cone_deg * Math.PI) / 180), cosInner = Math.cos((l.inner_cone_deg * Math.PI) / 180);
      const scale = 1 / Math.max(1e-3, cosInner - cosOuter);
      f.set([...l.position, TYPE_CODE[l.kind]], 0);
      f.set([...vec3.normalize(l.direction), l.range || 0], 4);
      f.set([...l.color, l.intensity], 8);
      f.set([scale, -cosOuter * scale, s.layer, s.far], 12);
      f.set([s.texel, 0, 0, 0], 16);
      f.set(s.matrix, 20);
    });
    gl.bindBuffer(gl.UNIFORM_BUFFER, this.lightBuffer);
    gl.bufferSubData(gl.UNIFORM_BUFFER, 0, new Uint8Array(data));
  }

  // The decoded lightmap frame itself (debug view).
  drawLightmap(width, height) {
    const gl = this.gl, p = this.lightmapView;
    gl.viewport(0, 0, width, height);
    gl.disable(gl.DEPTH_TEST);
    p.use();
    gl.activeTexture(gl.TEXTURE0 + UNIT.lightmap);
    gl.bindTexture(gl.TEXTURE_2D, this.lightmap);
    gl.uniform1i(p.loc('u_lightmap_frame'), UNIT.lightmap);
    gl.uniform1f(p.loc('u_lightmap_size'), Math.max(this.lightmapSize, 1));
    gl.uniform2fv(p.loc('u_tone'), this.tone);
    gl.uniform1f(p.loc('u_exposure_ev'), this.exposure);
    gl.uniform1i(p.loc('u_directional'), this.directional ? 1 : 0);
    gl.bindVertexArray(this.emptyVao);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    gl.bindVertexArray(null);
  }

  // camera: {position, forward, up, yfov, znear, zfar}
  draw(camera, width, height) {
    const gl = this.gl;
    if (!this.scene) return;
    gl.viewport(0, 0, width, height);
    gl.clearColor(0, 0, 0, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(gl.LESS);
    gl.disable(gl.CULL_FACE);
    const p = this.forward;
    p.use();
    const viewProj = multiply(perspective(camera.yfov, width / height, camera.znear, camera.zfar),
                              lookAt(camera.position, vec3.add(camera.position, camera.forward), camera.up));
    gl.uniformMatrix4fv(p.loc('u_view_proj'), false, viewProj);
    gl.uniform3fv(p.loc('u_camera_position'), camera.position);
    gl.uniform1f(p.loc('u_lightmap_size'), Math.max(this.lightmapSize, 1));
    gl.uniform2fv(p.loc('u_tone'), this.tone);
    gl.uniform1f(p.loc('u_exposure_ev'), this.exposure);
    gl.uniform1i(p.loc('u_output'), this.output);
    gl.uniform1i(p.loc('u_directional'), this.directional ? 1 : 0);
    gl.bindBufferBase(gl.UNIFORM_BUFFER, 0, this.lightBuffer);
    gl.activeTexture(gl.TEXTURE0 + UNIT.lightmap);
    gl.bindTexture(gl.TEXTURE_2D, this.lightmap);
    gl.uniform1i(p.loc('u_lightmap_frame'), UNIT.lightmap);
    gl.activeTexture(gl.TEXTURE0 + UNIT.shadow2d);
    gl.bindTexture(gl.TEXTURE_2D_ARRAY, this.shadow2d);
    gl.uniform1i(p.loc('u_shadow_2d'), UNIT.shadow2d);
    gl.activeTexture(gl.TEXTURE0 + UNIT.cube0);
    gl.bindTexture(gl.TEXTURE_CUBE_MAP, this.cubes[0]);
    gl.uniform1i(p.loc('u_shadow_cube0'), UNIT.cube0);
    gl.activeTexture(gl.TEXTURE0 + UNIT.cube1);
    gl.bindTexture(gl.TEXTURE_CUBE_MAP, this.cubes[1]);
    gl.uniform1i(p.loc('u_shadow_cube1'), UNIT.cube1);
    for (const d of this.draws) {
      const m = d.material;
      this.bindMaterial(p, m);
      gl.uniform1f(p.loc('u_metallic'), m.metallic);
      gl.uniform1f(p.loc('u_roughness'), m.roughness);
      gl.uniform3fv(p.loc('u_emission'), m.emission);
      gl.uniform1i(p.loc('u_gi'), this.gi && d.lit && this.lightmapSize > 0 ? 1 : 0);
      // As glTF says (and the native client does): a single-sided material's back faces are culled.
      if (m.doubleSided) gl.disable(gl.CULL_FACE);
      else gl.enable(gl.CULL_FACE);
      gl.bindVertexArray(d.vao);
      gl.drawElements(gl.TRIANGLES, d.count, gl.UNSIGNED_INT, 0);
    }
    gl.bindVertexArray(null);
    gl.disable(gl.CULL_FACE);
  }
}
