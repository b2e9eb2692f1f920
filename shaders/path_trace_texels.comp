// Texture-space path tracing (gi/gpu_path_tracer.h): for each listed texel,
// one more path from its surface point, accumulated into its running
// sums. Each path estimates the quantity the cone tracer stores in RGB, the
// indirect irradiance / pi (albedo-free): cosine-weighted directions, next-
// event estimation at the texel and at every hit to the punctual lights (as
// common/punctual_light.glsl evaluates them, shadowed by the BVH) and to the
// emissive triangles (chosen by power, MIS with the cosine-sampled hits by the
// power heuristic), Lambertian hits with base colour x (1 - metallic),
// Russian roulette from bounce u_roulette_from. The same estimator as the
// Embree reference (gi/reference_tracer.cpp), which tests hold it to.
#include "common/color.glsl"
#include "common/punctual_light.glsl"
#include "gi/bvh_trace.glsl"
#include "gi/directional_fit.glsl"

#ifndef LC_MAX_LIGHTS
#define LC_MAX_LIGHTS 16
#endif

layout(std140, binding = 0) uniform LightBlock {
    ivec4 u_light_count;
    LcLight u_lights[LC_MAX_LIGHTS];
};

layout(local_size_x = 64) in;

// Emissive triangles: slot + cumulative power (normalised to 1 at the end).
layout(std430, binding = 14) readonly buffer LcEmitters { vec2 lc_emitters[]; };
// Per refined texel: path origin (already off the surface) + packed texel, unit normal + unused.
layout(std430, binding = 15) readonly buffer LcTexels { vec4 lc_texels[]; };
// Work: texel indices to trace this dispatch.
layout(std430, binding = 16) readonly buffer LcWork { uint lc_work[]; };
// Per texel: RGB sum + path count; luminance sum, luminance^2 sum, first hits on back faces, non-finite paths.
layout(std430, binding = 17) buffer LcAccum { vec4 lc_sum[]; };
layout(std430, binding = 18) buffer LcMoments { vec4 lc_moments[]; };
layout(std430, binding = 20) buffer LcTruncated { uint lc_truncated_paths; };   // paths cut by the step budget
// Per texel: sum of luminance x (arrival direction - 2n/3), the moment
// directional specular's gradient is fitted from (gi/gpu_path_tracer.h
// directional_gradient); w: sum of |Cov^-1 m|^2 over paths (m: a path's
// moment), for the gradient's per-path variance.
layout(std430, binding = 21) buffer LcDirections { vec4 lc_directions[]; };

uniform uint u_offset;          // first work entry of this dispatch
uniform uint u_count;           // work entries in this dispatch
uniform uint u_seed;
uniform int u_max_bounces;
uniform int u_roulette_from;
uniform float u_epsilon;

const float LC_PI = 3.14159265358979;
const float LC_INF = 3.4e38;

// PCG hash (Jarzynski & Olano 2020) for seeding, PCG32-style steps after.
uint lc_pcg(uint v) {
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}
uint g_rng;
float lc_rand() {
    g_rng = g_rng * 747796405u + 2891336453u;
    uint word = ((g_rng >> ((g_rng >> 28u) + 4u)) ^ g_rng) * 277803737u;
    return float(((word >> 22u) ^ word) >> 8) * (1.0 / 16777216.0);
}

// Duff et al. 2017 frame, as the reference's cosine_direction.
vec3 lc_cosine_direction(vec3 n) {
    float u1 = lc_rand(), u2 = lc_rand();
    float r = sqrt(u1), phi = 2.0 * LC_PI * u2;
    float x = r * cos(phi), y = r * sin(phi), z = sqrt(max(0.0, 1.0 - u1));
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float b = n.x * n.y * a;
    vec3 t = vec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
    vec3 bt = vec3(b, s + n.y * n.y * a, -n.y);
    return normalize(x * t + y * bt + z * n);
}

float lc_power_heuristic(float a, float b) {
    float a2 = a * a, b2 = b * b;
    return a2 + b2 > 0.0 ? a2 / (a2 + b2) : 0.0;
}

// Shadow ray from q towards unit l, stopping short of `distance`.
bool lc_visible(vec3 q, vec3 l, float distance) {
    float tmax = distance >= 1e29 ? LC_INF : distance * (1.0 - 1e-5) - u_epsilon;
    if (!(tmax > 0.0)) return false;
    return !lc_occluded(q, l, tmax);
}

// The punctual lights' Lambertian reflection at q, over the albedo.
vec3 lc_punctual(vec3 q, vec3 ng) {
    vec3 sum = vec3(0.0);
    for (int i = 0; i < u_light_count.x && lc_step(); ++i) {
        LcLightSample s = lc_sample_light(u_lights[i], q);
        float c = dot(ng, s.l);
        if (c <= 0.0 || lc_luminance(s.radiance) <= 0.0) continue;
        if (lc_visible(q, s.l, s.distance)) sum += s.radiance * (c / LC_PI);
    }
    return sum;
}

// Emitter slot whose power interval holds u.
uint lc_pick_emitter(float u) {
    int lo = 0, hi = lc_emitters.length() - 1;
    while (lo < hi && lc_step()) {
        int mid = (lo + hi) / 2;
        if (lc_emitters[mid].y > u) hi = mid; else lo = mid + 1;
    }
    return floatBitsToUint(lc_emitters[lo].x);
}

// Next-event estimation of the emission arriving at x (normal n), cosine-
// weighted, MIS-weighted against the cosine-sampled direction; the direction
// it arrives from in g_emitter_dir.
vec3 g_emitter_dir;
vec3 lc_emitter_sample(vec3 x, vec3 n) {
    if (lc_emitters.length() == 0) return vec3(0.0);
    uint slot = lc_pick_emitter(lc_rand());
    float su = sqrt(lc_rand()), w = lc_rand();
    vec2 uv = vec2(su * (1.0 - w), su * w);
    vec4 g0 = lc_tri_geom[3u * slot], g1 = lc_tri_geom[3u * slot + 1u], g2 = lc_tri_geom[3u * slot + 2u];
    vec3 y = g0.xyz + uv.x * g1.xyz + uv.y * g2.xyz;
    vec3 to = y - x;
    float d2 = dot(to, to);
    if (!(d2 > 0.0)) return vec3(0.0);
    float d = sqrt(d2);
    vec3 l = to / d;
    float cos_x = dot(n, l);
    uint m = lc_tri_material(slot);
    vec4 emission = lc_materials[3u * m + 1u];
    bool double_sided = emission.w > 0.5;
    float cos_y = -dot(lc_tri_shade[3u * slot].xyz, l);
    if (cos_x <= 0.0 || (cos_y <= 0.0 && !double_sided)) return vec3(0.0);
    cos_y = abs(cos_y);
    if (!(cos_y > 1e-7)) return vec3(0.0);
    if (!lc_alpha_passes(slot, uv)) return vec3(0.0);   // a hole
    float pdf_light = g1.w * d2 / cos_y;
    float pdf_cosine = cos_x / LC_PI;
    if (!(pdf_light > 0.0) || isinf(pdf_light) || !lc_visible(x, l, d)) return vec3(0.0);
    g_emitter_dir = l;
    return emission.rgb * (pdf_cosine / pdf_light * lc_power_heuristic(pdf_light, pdf_cosine));
}

// MIS weight of emission found by the cosine-sampled direction.
float lc_hit_weight(uint slot, vec3 n, vec3 dir, vec3 ng, float t) {
    float area_pdf = lc_tri_geom[3u * slot + 1u].w;
    if (area_pdf == 0.0) return 1.0;
    float cos_y = abs(dot(dir, ng));
    if (!(cos_y > 0.0)) return 0.0;
    float pdf_light = area_pdf * t * t / cos_y;
    if (isinf(pdf_light)) return 0.0;
    float pdf_cosine = max(dot(n, dir), 0.0) / LC_PI;
    return lc_power_heuristic(pdf_cosine, pdf_light);
}

// One path's radiance from first direction dir; back: its first hit was a
// back face; at_origin, origin_dir: the part from next-event estimation at
// the origin and the direction it came from (the rest came along dir).
vec3 lc_trace_path(vec3 origin, vec3 normal, vec3 dir, out bool back, out vec3 at_origin, out vec3 origin_dir) {
    back = false;
    g_emitter_dir = normal;
    at_origin = lc_emitter_sample(origin, normal);
    origin_dir = g_emitter_dir;
    vec3 radiance = at_origin;
    vec3 throughput = vec3(1.0);
    for (int bounce = 1; bounce <= u_max_bounces && lc_step(); ++bounce) {
        LcHit h;
        bool hit = lc_bvh_query(origin, dir, LC_INF, false, h);
        if (g_truncated || !hit) break;   // no environment light (or the step budget is spent: the tail is lost)
        vec3 ng = lc_tri_shade[3u * h.slot].xyz;
        if (ng == vec3(0.0)) break;
        bool front = dot(dir, ng) < 0.0;
        if (bounce == 1) back = !front;
        if (!front) ng = -ng;   // a wall's back reflects like its front
        uint m = lc_tri_material(h.slot);
        vec4 emission = lc_materials[3u * m + 1u];
        if (front || emission.w > 0.5) radiance += throughput * emission.rgb * lc_hit_weight(h.slot, normal, dir, ng, h.t);
        vec4 g0 = lc_tri_geom[3u * h.slot];
        vec3 p = g0.xyz + h.uv.x * lc_tri_geom[3u * h.slot + 1u].xyz + h.uv.y * lc_tri_geom[3u * h.slot + 2u].xyz;
        vec3 albedo = lc_base_color(h.slot, h.uv).rgb * (1.0 - lc_materials[3u * m + 2u].x);
        vec3 q = p + ng * u_epsilon;
        if (albedo == vec3(0.0)) break;
        radiance += throughput * albedo * lc_punctual(q, ng);
        if (bounce < u_max_bounces) radiance += throughput * albedo * lc_emitter_sample(q, ng);
        throughput *= albedo;
        if (bounce >= u_roulette_from) {
            float keep = min(max(throughput.r, max(throughput.g, throughput.b)), 0.95);
            if (!(keep > 0.0) || lc_rand() >= keep) break;
            throughput /= keep;
        }
        origin = q;
        normal = ng;
        dir = lc_cosine_direction(ng);
    }
    return radiance;
}

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= u_count) return;
    uint texel = lc_work[u_offset + i];
    vec4 o = lc_texels[2u * texel];
    vec3 n = lc_texels[2u * texel + 1u].xyz;
    vec4 sum = lc_sum[texel];
    vec4 mom = lc_moments[texel];
    vec4 directional = lc_directions[texel];
    // An independent stream per texel and per sample count so far. One path
    // per invocation: a loop of paths here came out of Mesa's llvmpipe with
    // fewer iterations than asked (at most 32; tests/test_path_tracer.cpp),
    // so more paths per texel are more dispatches.
    g_rng = lc_pcg(lc_pcg(texel ^ (u_seed * 0x9E3779B9u)) + uint(sum.w + mom.w));
    bool back;
    vec3 at_origin, origin_dir;
    vec3 first = lc_cosine_direction(n);
    vec3 L = lc_trace_path(o.xyz, n, first, back, at_origin, origin_dir);
    if (any(isnan(L)) || any(isinf(L))) {
        mom.w += 1.0;
    } else {
        float y = lc_luminance(L);
        sum += vec4(L, 1.0);
        mom.xyz += vec3(y, y * y, back ? 1.0 : 0.0);
        // Each part of the path's light weighs the direction it arrived from.
        float y_origin = lc_luminance(at_origin);
        vec3 anchor = (2.0 / 3.0) * n;
        vec3 m = (y - y_origin) * (first - anchor) + y_origin * (origin_dir - anchor);
        vec3 fitted = lc_gradient_fit(m, n);
        directional += vec4(m, dot(fitted, fitted));
    }
    if (g_truncated) atomicAdd(lc_truncated_paths, 1u);
    lc_sum[texel] = sum;
    lc_moments[texel] = mom;
    lc_directions[texel] = directional;
}
