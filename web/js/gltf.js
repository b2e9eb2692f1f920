// A small glTF 2.0 reader for the scenes lightcast serves (engine/gltf_writer:
// world-space meshes, float attributes, TEXCOORD_1 = lightmap UV, PNG images,
// KHR_lights_punctual, perspective cameras). Node transforms are applied, so
// other simple glTF files load too. Errors name what is wrong.
import { rotate, vec3 } from './math.js';

const COMPONENTS = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4 };
const ARRAY_OF = { 5120: Int8Array, 5121: Uint8Array, 5122: Int16Array, 5123: Uint16Array, 5125: Uint32Array, 5126: Float32Array };

function readAccessor(doc, buffers, index, what) {
  const a = doc.accessors?.[index];
  if (!a) throw new Error(`glTF: ${what}: accessor ${index} does not exist`);
  const view = doc.bufferViews?.[a.bufferView];
  if (!view) throw new Error(`glTF: ${what}: accessor ${index} has no buffer view`);
  const Type = ARRAY_OF[a.componentType];
  const n = COMPONENTS[a.type];
  if (!Type || !n) throw new Error(`glTF: ${what}: unsupported accessor type ${a.type}/${a.componentType}`);
  const buffer = buffers[view.buffer];
  const size = Type.BYTES_PER_ELEMENT;
  const stride = view.byteStride || n * size;
  const start = (view.byteOffset || 0) + (a.byteOffset || 0);
  if (start + stride * (a.count - 1) + n * size > buffer.byteLength)
    throw new Error(`glTF: ${what}: accessor ${index} runs past its buffer`);
  const out = new Type(a.count * n);
  if (stride === n * size && start % size === 0) {
    out.set(new Type(buffer, start, a.count * n));
  } else {
    const dv = new DataView(buffer);
    const get = { 1: 'getInt8', 2: 'getUint16', 4: Type === Float32Array ? 'getFloat32' : 'getUint32' }[size];
    for (let i = 0; i < a.count; ++i)
      for (let c = 0; c < n; ++c) out[i * n + c] = dv[get](start + i * stride + c * size, true);
  }
  return { data: out, components: n, count: a.count, normalized: !!a.normalized, type: a.componentType };
}

function toFloat(acc) {
  if (acc.data instanceof Float32Array) return acc.data;
  const max = { 5121: 255, 5123: 65535, 5120: 127, 5122: 32767 }[acc.type] || 1;
  return Float32Array.from(acc.data, (v) => (acc.normalized ? v / max : v));
}

function nodeMatrix(node) {
  if (node.matrix) return node.matrix;
  const t = node.translation || [0, 0, 0], r = node.rotation || [0, 0, 0, 1], s = node.scale || [1, 1, 1];
  const [x, y, z, w] = r;
  return [
    (1 - 2 * (y * y + z * z)) * s[0], 2 * (x * y + z * w) * s[0], 2 * (x * z - y * w) * s[0], 0,
    2 * (x * y - z * w) * s[1], (1 - 2 * (x * x + z * z)) * s[1], 2 * (y * z + x * w) * s[1], 0,
    2 * (x * z + y * w) * s[2], 2 * (y * z - x * w) * s[2], (1 - 2 * (x * x + y * y)) * s[2], 0,
    t[0], t[1], t[2], 1,
  ];
}

function mul(a, b) {
  const o = new Array(16).fill(0);
  for (let c = 0; c < 4; ++c) for (let r = 0; r < 4; ++r) for (let k = 0; k < 4; ++k) o[c * 4 + r] += a[k * 4 + r] * b[c * 4 + k];
  return o;
}

const point = (m, p) => [m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12], m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13], m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14]];
const dir = (m, d) => vec3.normalize([m[0] * d[0] + m[4] * d[1] + m[8] * d[2], m[1] * d[0] + m[5] * d[1] + m[9] * d[2], m[2] * d[0] + m[6] * d[1] + m[10] * d[2]]);

async function loadImage(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  return createImageBitmap(await response.blob(), { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
}

// Returns {meshes: [{positions, normals, uv0, uv1, indices, material}], materials,
// images (ImageBitmap or null), lights, cameras, bounds: {min, max}}.
export async function loadGltf(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  const doc = await response.json();
  if (!doc.asset || !String(doc.asset.version).startsWith('2')) throw new Error(`${url}: not glTF 2.0`);
  const base = new URL(url, location.href);
  const buffers = await Promise.all((doc.buffers || []).map(async (b, i) => {
    if (!b.uri) throw new Error(`glTF: buffer ${i} has no uri (GLB is not supported by the page)`);
    const r = await fetch(new URL(b.uri, base));
    if (!r.ok) throw new Error(`glTF: buffer ${i} (${b.uri}): HTTP ${r.status}`);
    const data = await r.arrayBuffer();
    if (data.byteLength < b.byteLength) throw new Error(`glTF: buffer ${i} is truncated`);
    return data;
  }));
  const images = await Promise.all((doc.images || []).map((img) =>
    img.uri ? loadImage(new URL(img.uri, base)).catch((e) => { console.warn(`glTF image ${img.uri}: ${e.message}; using the factor`); return null; }) : null));

  const materials = (doc.materials || []).map((m) => {
    const pbr = m.pbrMetallicRoughness || {};
    const strength = m.extensions?.KHR_materials_emissive_strength?.emissiveStrength ?? 1;
    const texture = pbr.baseColorTexture ? doc.textures?.[pbr.baseColorTexture.index]?.source : undefined;
    return {
      baseColor: pbr.baseColorFactor || [1, 1, 1, 1],
      metallic: pbr.metallicFactor ?? 1,
      roughness: pbr.roughnessFactor ?? 1,
      emission: vec3.scale(m.emissiveFactor || [0, 0, 0], strength),
      image: texture ?? -1,
      alphaMask: m.alphaMode === 'MASK',
      alphaCutoff: m.alphaCutoff ?? 0.5,
      doubleSided: m.doubleSided === true,
    };
  });
  if (!materials.length) materials.push({ baseColor: [1, 1, 1, 1], metallic: 0, roughness: 1, emission: [0, 0, 0], image: -1, alphaMask: false, alphaCutoff: 0.5, doubleSided: false });

  const meshes = [], lights = [], cameras = [];
  const bounds = { min: [Infinity, Infinity, Infinity], max: [-Infinity, -Infinity, -Infinity] };
  const visit = (index, parent) => {
    const node = doc.nodes[index];
    const m = mul(parent, nodeMatrix(node));
    if (node.mesh !== undefined) {
      for (const [p, prim] of (doc.meshes[node.mesh].primitives || []).entries()) {
        if ((prim.mode ?? 4) !== 4) continue;   // triangles only
        const what = `mesh ${node.mesh} primitive ${p}`;
        const pos = toFloat(readAccessor(doc, buffers, prim.attributes.POSITION, what + ' POSITION'));
        const count = pos.length / 3;
        const nrm = prim.attributes.NORMAL !== undefined ? toFloat(readAccessor(doc, buffers, prim.attributes.NORMAL, what + ' NORMAL')) : null;
        const uv0 = prim.attributes.TEXCOORD_0 !== undefined ? toFloat(readAccessor(doc, buffers, prim.attributes.TEXCOORD_0, what + ' TEXCOORD_0')) : new Float32Array(count * 2);
        const uv1 = prim.attributes.TEXCOORD_1 !== undefined ? toFloat(readAccessor(doc, buffers, prim.attributes.TEXCOORD_1, what + ' TEXCOORD_1')) : null;
        if (!uv1) console.warn(`glTF ${what}: no TEXCOORD_1, drawn without the lightmap`);
        let indices = prim.indices !== undefined ? readAccessor(doc, buffers, prim.indices, what + ' indices').data : Uint32Array.from({ length: count }, (_, i) => i);
        indices = Uint32Array.from(indices);
        for (const i of indices) if (i >= count) throw new Error(`glTF ${what}: index ${i} is out of range (${count} vertices)`);
        const positions = new Float32Array(pos.length), normals = new Float32Array(pos.length);
        for (let v = 0; v < count; ++v) {
          const w = point(m, [pos[v * 3], pos[v * 3 + 1], pos[v * 3 + 2]]);
          positions.set(w, v * 3);
          for (let k = 0; k < 3; ++k) { bounds.min[k] = Math.min(bounds.min[k], w[k]); bounds.max[k] = Math.max(bounds.max[k], w[k]); }
          if (nrm) normals.set(dir(m, [nrm[v * 3], nrm[v * 3 + 1], nrm[v * 3 + 2]]), v * 3);
        }
        // A mirroring transform turns the winding: swap it back so counter-clockwise stays the front
        // face (culling of single-sided materials), as the native loader does.
        const det = m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) + m[8] * (m[1] * m[6] - m[5] * m[2]);
        if (det < 0) for (let t = 0; t + 2 < indices.length; t += 3) [indices[t + 1], indices[t + 2]] = [indices[t + 2], indices[t + 1]];
        if (!nrm) flatNormals(positions, indices, normals);
        meshes.push({ positions, normals, uv0, uv1: uv1 || new Float32Array(count * 2), hasLightmap: !!uv1, indices, material: Math.min(prim.material ?? 0, materials.length - 1) });
      }
    }
    const q = quatOfMatrix(m);
    const light = node.extensions?.KHR_lights_punctual;
    if (light !== undefined) {
      const l = doc.extensions.KHR_lights_punctual.lights[light.light];
      lights.push({
        kind: l.type, name: l.name || '', position: point(m, [0, 0, 0]), direction: rotate(q, [0, 0, -1]),
        color: l.color || [1, 1, 1], intensity: l.intensity ?? 1, range: l.range || 0,
        inner_cone_deg: ((l.spot?.innerConeAngle ?? 0) * 180) / Math.PI,
        outer_cone_deg: ((l.spot?.outerConeAngle ?? Math.PI / 4) * 180) / Math.PI,
      });
    }
    if (node.camera !== undefined) {
      const c = doc.cameras[node.camera];
      if (c.type === 'perspective') cameras.push({ position: point(m, [0, 0, 0]), forward: rotate(q, [0, 0, -1]), up: rotate(q, [0, 1, 0]), yfov: c.perspective.yfov, znear: c.perspective.znear, zfar: c.perspective.zfar || 0 });
    }
    for (const child of node.children || []) visit(child, m);
  };
  const identity = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
  const roots = doc.scenes?.[doc.scene ?? 0]?.nodes ?? (doc.nodes || []).map((_, i) => i);
  for (const r of roots) visit(r, identity);
  if (!meshes.length) throw new Error(`${url}: no triangles to draw`);
  return { meshes, materials, images, lights, cameras, bounds };
}

function flatNormals(positions, indices, normals) {
  for (let t = 0; t + 2 < indices.length; t += 3) {
    const [a, b, c] = [indices[t], indices[t + 1], indices[t + 2]].map((i) => [positions[i * 3], positions[i * 3 + 1], positions[i * 3 + 2]]);
    const n = vec3.normalize(vec3.cross(vec3.sub(b, a), vec3.sub(c, a)));
    for (const i of [indices[t], indices[t + 1], indices[t + 2]]) normals.set(n, i * 3);
  }
}

function quatOfMatrix(m) {
  const c0 = vec3.normalize([m[0], m[1], m[2]]), c1 = vec3.normalize([m[4], m[5], m[6]]), c2 = vec3.normalize([m[8], m[9], m[10]]);
  const trace = c0[0] + c1[1] + c2[2];
  if (trace > 0) {
    const s = Math.sqrt(trace + 1) * 2;
    return [(c1[2] - c2[1]) / s, (c2[0] - c0[2]) / s, (c0[1] - c1[0]) / s, 0.25 * s];
  }
  if (c0[0] > c1[1] && c0[0] > c2[2]) {
    const s = Math.sqrt(1 + c0[0] - c1[1] - c2[2]) * 2;
    return [0.25 * s, (c1[0] + c0[1]) / s, (c2[0] + c0[2]) / s, (c1[2] - c2[1]) / s];
  }
  if (c1[1] > c2[2]) {
    const s = Math.sqrt(1 + c1[1] - c0[0] - c2[2]) * 2;
    return [(c1[0] + c0[1]) / s, 0.25 * s, (c2[1] + c1[2]) / s, (c2[0] - c0[2]) / s];
  }
  const s = Math.sqrt(1 + c2[2] - c0[0] - c1[1]) * 2;
  return [(c2[0] + c0[2]) / s, (c2[1] + c1[2]) / s, 0.25 * s, (c0[1] - c1[0]) / s];
}
