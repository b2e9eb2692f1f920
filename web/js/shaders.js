// The page's GLSL programs: sources from the server's shaders/ folder (next
// to this page, so it works behind a path prefix), includes expanded by
// web/three/glsl.js as the native loader does.
import { GlslLibrary } from '../three/glsl.js';

const library = new GlslLibrary(new URL('shaders/', location.href));

export async function loadShader(path, defines = []) {
  const body = await library.expand(path);
  return ['#version 300 es', ...defines.map((d) => `#define ${d}`), body].join('\n');
}

function compile(gl, type, source, name) {
  const s = gl.createShader(type);
  gl.shaderSource(s, source);
  gl.compileShader(s);
  if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(`shader ${name} does not compile:\n${gl.getShaderInfoLog(s)}`);
  return s;
}

// A linked program with attribute locations fixed (a_position 0, a_normal 1,
// a_uv0 2, a_uv1 3) and a uniform-location cache.
export async function createProgram(gl, vertexPath, fragmentPath) {
  const [vs, fs] = await Promise.all([loadShader(vertexPath), loadShader(fragmentPath)]);
  const p = gl.createProgram();
  gl.attachShader(p, compile(gl, gl.VERTEX_SHADER, vs, vertexPath));
  gl.attachShader(p, compile(gl, gl.FRAGMENT_SHADER, fs, fragmentPath));
  ['a_position', 'a_normal', 'a_uv0', 'a_uv1'].forEach((a, i) => gl.bindAttribLocation(p, i, a));
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(`program ${vertexPath} + ${fragmentPath} does not link:\n${gl.getProgramInfoLog(p)}`);
  const locations = new Map();
  return {
    program: p,
    use: () => gl.useProgram(p),
    loc(name) {
      if (!locations.has(name)) locations.set(name, gl.getUniformLocation(p, name));
      return locations.get(name);
    },
  };
}
