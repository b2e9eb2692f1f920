// Column-major 4x4 matrices and small vector helpers, matching glm's
// lookAt / perspective / ortho (OpenGL clip space, z in [-1, 1]) so the page's
// shadow maps and cameras equal the native renderer's.

export const vec3 = {
  add: (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]],
  sub: (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]],
  scale: (a, s) => [a[0] * s, a[1] * s, a[2] * s],
  dot: (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2],
  cross: (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]],
  length: (a) => Math.hypot(a[0], a[1], a[2]),
  normalize(a) {
    const l = Math.hypot(a[0], a[1], a[2]);
    return l > 0 ? [a[0] / l, a[1] / l, a[2] / l] : [0, 0, 0];
  },
};

export function multiply(a, b) {
  const out = new Float32Array(16);
  for (let c = 0; c < 4; ++c)
    for (let r = 0; r < 4; ++r) {
      let s = 0;
      for (let k = 0; k < 4; ++k) s += a[k * 4 + r] * b[c * 4 + k];
      out[c * 4 + r] = s;
    }
  return out;
}

export function lookAt(eye, center, up) {
  const f = vec3.normalize(vec3.sub(center, eye));
  const s = vec3.normalize(vec3.cross(f, up));
  const u = vec3.cross(s, f);
  return new Float32Array([
    s[0], u[0], -f[0], 0,
    s[1], u[1], -f[1], 0,
    s[2], u[2], -f[2], 0,
    -vec3.dot(s, eye), -vec3.dot(u, eye), vec3.dot(f, eye), 1,
  ]);
}

export function perspective(fovy, aspect, near, far) {
  const t = Math.tan(fovy / 2);
  const m = new Float32Array(16);
  m[0] = 1 / (aspect * t);
  m[5] = 1 / t;
  m[10] = -(far + near) / (far - near);
  m[11] = -1;
  m[14] = -(2 * far * near) / (far - near);
  return m;
}

export function ortho(l, r, b, t, n, f) {
  const m = new Float32Array(16);
  m[0] = 2 / (r - l);
  m[5] = 2 / (t - b);
  m[10] = -2 / (f - n);
  m[12] = -(r + l) / (r - l);
  m[13] = -(t + b) / (t - b);
  m[14] = -(f + n) / (f - n);
  m[15] = 1;
  return m;
}

// Rotates v by the unit quaternion q = [x, y, z, w].
export function rotate(q, v) {
  const [x, y, z, w] = q;
  const u = [x, y, z];
  const t = vec3.scale(vec3.cross(u, v), 2);
  return vec3.add(vec3.add(v, vec3.scale(t, w)), vec3.cross(u, t));
}

// Camera-to-world rotation of a camera looking along `forward` with `up`
// (it looks down its -z): the quaternion the protocol's camera message takes.
export function quatFromBasis(forward, up) {
  const f = vec3.normalize(forward);
  const r = vec3.normalize(vec3.cross(f, up));
  const u = vec3.cross(r, f);
  const b = [-f[0], -f[1], -f[2]];   // camera +z
  // Columns r, u, b of the rotation matrix.
  const m00 = r[0], m01 = u[0], m02 = b[0];
  const m10 = r[1], m11 = u[1], m12 = b[1];
  const m20 = r[2], m21 = u[2], m22 = b[2];
  const trace = m00 + m11 + m22;
  let x, y, z, w;
  if (trace > 0) {
    const s = Math.sqrt(trace + 1) * 2;
    w = 0.25 * s; x = (m21 - m12) / s; y = (m02 - m20) / s; z = (m10 - m01) / s;
  } else if (m00 > m11 && m00 > m22) {
    const s = Math.sqrt(1 + m00 - m11 - m22) * 2;
    w = (m21 - m12) / s; x = 0.25 * s; y = (m01 + m10) / s; z = (m02 + m20) / s;
  } else if (m11 > m22) {
    const s = Math.sqrt(1 + m11 - m00 - m22) * 2;
    w = (m02 - m20) / s; x = (m01 + m10) / s; y = 0.25 * s; z = (m12 + m21) / s;
  } else {
    const s = Math.sqrt(1 + m22 - m00 - m11) * 2;
    w = (m10 - m01) / s; x = (m02 + m20) / s; y = (m12 + m21) / s; z = 0.25 * s;
  }
  return [x, y, z, w];
}

export function anyPerpendicular(d) {
  return Math.abs(d[1]) < 0.99 ? [0, 1, 0] : [1, 0, 0];
}
