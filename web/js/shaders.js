// Loads GLSL from the server's /shaders/ (the repository's shaders/ folder)
// and expands #include "path" (relative to that folder) as the native loader
// does, so the page compiles the same shaders/common/ sources.
const cache = new Map();

async function fetchSource(path) {
  if (!cache.has(path)) {
    cache.set(path, fetch(`/shaders/${path}`).then(async (r) => {
      if (!r.ok) throw new Error(`shader ${path}: HTTP ${r.status}`);
      return r.text();
    }));
  }
  return cache.get(path);
}

async function expand(path, stack) {
  if (stack.includes(path)) throw new Error(`shader ${path}: recursive #include (${stack.join(' -> ')})`);
  const text = await fetchSource(path);
  const lines = text.split('\n');
  const out = [];
  for (const line of lines) {
    const m = line.match(/^\s*#include\s+"([^"]+)"/);
    out.push(m ? await expand(m[1], [...stack, path]) : line);
  }
  return out.join('\n');
}

export async function loadShader(path, defines = []) {
  const body = await expand(path, []);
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
