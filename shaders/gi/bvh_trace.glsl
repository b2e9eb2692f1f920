// Ray queries against the scene's triangle BVH (gi/bvh.h, uploaded by
// gi/gpu_path_tracer.cpp): closest hit and occlusion, with alpha-masked
// materials letting rays through where the base colour's alpha is below the
// cutoff (as the Embree reference's filter does).
#ifndef LC_BVH_TRACE_GLSL
#define LC_BVH_TRACE_GLSL

#define LC_BVH_STACK 64

// Mesa's llvmpipe ends every loop of a shader once the loop iterations of an
// invocation group (8 lanes) add up to 65535, silently: a traversal cut there
// misses its hits. Each lane counts its own iterations here; past
// LC_STEP_BUDGET (8 lanes x 8000 < 65535) queries give up and report it, so
// the caller ends the path instead of trusting a cut traversal.
#ifndef LC_STEP_BUDGET
#define LC_STEP_BUDGET 8000u
#endif
uint g_steps = 0u;
bool g_truncated = false;
bool lc_step() {
    g_steps += 1u;
    if (g_steps > LC_STEP_BUDGET) g_truncated = true;
    return !g_truncated;
}

// Node: lo.xyz + (inner: second child | leaf: first slot), hi.xyz + count (0 = inner).
layout(std430, binding = 10) readonly buffer LcBvhNodes { vec4 lc_nodes[]; };
// Per triangle slot (BVH order), three vec4: corner a + material (| 0x80000000
// when alpha-masked, | 0x40000000 when textured), edge ab + light-sampling area pdf (0: not an emitter),
// edge ac + unused.
layout(std430, binding = 11) readonly buffer LcTriGeometry { vec4 lc_tri_geom[]; };
// Per slot, three vec4: oriented face normal + unused, uv0 of a and b, uv0 of c + unused.
layout(std430, binding = 12) readonly buffer LcTriShading { vec4 lc_tri_shade[]; };
// Per material, three vec4: base colour; emission rgb + double-sided flag;
// metallic, alpha cutoff (< 0: opaque), texture layer (< 0: none), unused.
layout(std430, binding = 13) readonly buffer LcMaterials { vec4 lc_materials[]; };
layout(binding = 24) uniform sampler2DArray u_base_color_layers;   // sRGB, decoded by the sampler

struct LcHit {
    uint slot;
    float t;
    vec2 uv;   // barycentrics of corners b and c (Embree's u, v)
};

uint lc_tri_material(uint slot) { return floatBitsToUint(lc_tri_geom[3u * slot].w) & 0x3fffffffu; }
bool lc_tri_masked(uint slot) { return (floatBitsToUint(lc_tri_geom[3u * slot].w) & 0x80000000u) != 0u; }

vec2 lc_tri_uv0(uint slot, vec2 uv) {
    vec4 ab = lc_tri_shade[3u * slot + 1u];
    vec2 c = lc_tri_shade[3u * slot + 2u].xy;
    return (1.0 - uv.x - uv.y) * ab.xy + uv.x * ab.zw + uv.y * c;
}

vec4 lc_base_color(uint slot, vec2 uv) {
    uint m = lc_tri_material(slot);
    vec4 c = lc_materials[3u * m];
    float layer = lc_materials[3u * m + 2u].z;
    bool textured = (floatBitsToUint(lc_tri_geom[3u * slot].w) & 0x40000000u) != 0u;
    if (textured && layer >= 0.0) c *= textureLod(u_base_color_layers, vec3(lc_tri_uv0(slot, uv), layer), 0.0);
    return c;
}

// A hit on a masked triangle where its texture is transparent does not count.
bool lc_alpha_passes(uint slot, vec2 uv) {
    if (!lc_tri_masked(slot)) return true;
    float cutoff = lc_materials[3u * lc_tri_material(slot) + 2u].y;
    return lc_base_color(slot, uv).a >= cutoff;
}

// Möller-Trumbore; t in (0, tmax).
bool lc_hit_triangle(uint slot, vec3 o, vec3 d, float tmax, out float t, out vec2 uv) {
    vec3 a = lc_tri_geom[3u * slot].xyz;
    vec3 e1 = lc_tri_geom[3u * slot + 1u].xyz;
    vec3 e2 = lc_tri_geom[3u * slot + 2u].xyz;
    vec3 pv = cross(d, e2);
    float det = dot(e1, pv);
    if (abs(det) < 1e-30) return false;
    float inv = 1.0 / det;
    vec3 tv = o - a;
    float u = dot(tv, pv) * inv;
    if (u < 0.0 || u > 1.0) return false;
    vec3 qv = cross(tv, e1);
    float v = dot(d, qv) * inv;
    if (v < 0.0 || u + v > 1.0) return false;
    t = dot(e2, qv) * inv;
    uv = vec2(u, v);
    return t > 0.0 && t < tmax;
}

// Entry distance of the ray into node i's box, or a miss (> tmax).
float lc_enter_box(uint i, vec3 o, vec3 inv_d, float tmax) {
    vec3 lo = lc_nodes[2u * i].xyz, hi = lc_nodes[2u * i + 1u].xyz;
    vec3 t0 = (lo - o) * inv_d, t1 = (hi - o) * inv_d;
    vec3 tn = min(t0, t1), tf = max(t0, t1);
    float enter = max(max(tn.x, tn.y), max(tn.z, 0.0));
    float leave = min(min(tf.x, tf.y), min(tf.z, tmax));
    return enter <= leave ? enter : 3.4e38;
}

// Closest hit along o + t d, t in (0, tmax); any_hit: stop at the first one.
// Unreliable once g_truncated is set (the step budget ran out).
bool lc_bvh_query(vec3 o, vec3 d, float tmax, bool any_hit, out LcHit hit) {
    hit.slot = 0u;
    hit.t = tmax;
    hit.uv = vec2(0.0);
    if (lc_nodes.length() == 0) return false;
    // Axis-parallel rays: a huge inverse keeps the slab test finite enough.
    vec3 inv_d = 1.0 / mix(d, vec3(1e-30), lessThan(abs(d), vec3(1e-30)));
    bool found = false;
    uint stack[LC_BVH_STACK];
    int top = 0;
    uint node = 0u;
    if (lc_enter_box(0u, o, inv_d, tmax) > tmax) return false;
    while (lc_step()) {
        vec4 lo = lc_nodes[2u * node], hi = lc_nodes[2u * node + 1u];
        uint count = floatBitsToUint(hi.w);
        if (count > 0u) {
            uint first = floatBitsToUint(lo.w);
            for (uint k = 0u; k < count && lc_step(); ++k) {
                float t;
                vec2 uv;
                uint slot = first + k;
                if (lc_hit_triangle(slot, o, d, hit.t, t, uv) && lc_alpha_passes(slot, uv)) {
                    hit.slot = slot;
                    hit.t = t;
                    hit.uv = uv;
                    found = true;
                    if (any_hit) return true;
                }
            }
        } else {
            uint a = node + 1u, b = floatBitsToUint(lo.w);
            float ta = lc_enter_box(a, o, inv_d, hit.t), tb = lc_enter_box(b, o, inv_d, hit.t);
            bool hit_a = ta <= hit.t, hit_b = tb <= hit.t;
            if (hit_a && hit_b) {
                // Nearer first; the other waits on the stack.
                if (tb < ta) { uint s = a; a = b; b = s; }
                if (top < LC_BVH_STACK) stack[top++] = b;
                node = a;
                continue;
            }
            if (hit_a) { node = a; continue; }
            if (hit_b) { node = b; continue; }
        }
        // Pop until a node the ray still reaches before the best hit.
        bool next = false;
        while (top > 0 && lc_step()) {
            node = stack[--top];
            if (lc_enter_box(node, o, inv_d, hit.t) <= hit.t) { next = true; break; }
        }
        if (!next) break;
    }
    return found;
}

// A cut query counts as occluded: the path loses that light, it gains none.
bool lc_occluded(vec3 o, vec3 d, float tmax) {
    LcHit h;
    return lc_bvh_query(o, d, tmax, true, h) || g_truncated;
}

#endif
