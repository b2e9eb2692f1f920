// Progressive refinement, between tracing and publishing (gi/lightmap_refiner.h):
// an open texel pools its neighbours' paths with its own, so that a texel
// with few paths has the noise of many. A neighbour counts when it lies on
// the same surface (normals agree; within the window its world distance
// matches its atlas distance and it stays in the texel's plane) and its mean
// agrees with the texel's within u_filter_sigmas of their combined standard
// error, by a Gaussian weight. That test tightens as the errors shrink, so
// the pooling fades out where it would bias (gradients, contact shadows);
// a converged texel publishes its own paths alone (refine_resolve.comp).
// Runs only when the sums changed; the resolve of every frame reads its result.
// The directional moments (directional specular's gradient,
// refine_direction.comp) are pooled with the same weights, with the
// luminance sums they are divided by.
#include "gi/refine_state.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(std430, binding = 17) readonly buffer LcAccum { vec4 lc_sum[]; };
layout(std430, binding = 18) readonly buffer LcMoments { vec4 lc_moments[]; };
layout(std430, binding = 20) writeonly buffer LcPooled { vec4 lc_pooled[]; };
layout(std430, binding = 21) readonly buffer LcDirections { vec4 lc_directions[]; };   // moment, |Cov^-1 m|^2
layout(std430, binding = 22) writeonly buffer LcPooledDirections { vec4 lc_pooled_directions[]; };   // moment, sum Y

layout(binding = 5) uniform sampler2D u_tsg_position;   // w = validity
layout(binding = 6) uniform sampler2D u_tsg_normal;
layout(r32i, binding = 0) uniform readonly iimage2D u_texel_map;

#include "gi/same_surface.glsl"

uniform int u_resolution;
uniform int u_filter_radius;    // texels; 0: each texel its own paths only
uniform float u_filter_sigmas;  // neighbours whose mean differs by more standard errors count less

// Squared standard error of a texel's mean luminance.
float lc_mean_se2(vec4 sum, vec4 mom) { return lc_refine_variance(sum, mom) / sum.w; }

// The texel's paths pooled with its neighbours': RGB sum + weighted path
// count; `directional`: the directional moment + luminance sum, pooled alike.
vec4 lc_pool(ivec2 t, vec4 sum, vec4 mom, int i, out vec4 directional) {
    vec4 pooled = sum;
    directional = vec4(lc_directions[i].xyz, mom.x);
    if (u_filter_radius <= 0 || sum.w < 2.0) return pooled;
    float h = lc_texel_world_size(t, u_resolution);
    if (h <= 0.0) return pooled;
    vec3 p = texelFetch(u_tsg_position, t, 0).xyz;
    vec3 nrm = texelFetch(u_tsg_normal, t, 0).xyz;
    float mean = mom.x / sum.w;
    float se2 = lc_mean_se2(sum, mom);
    for (int dy = -u_filter_radius; dy <= u_filter_radius; ++dy)
        for (int dx = -u_filter_radius; dx <= u_filter_radius; ++dx) {
            ivec2 q = t + ivec2(dx, dy);
            if ((dx == 0 && dy == 0) || any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, ivec2(u_resolution)))) continue;
            int j = imageLoad(u_texel_map, q).r;
            if (j < 0) continue;
            vec4 sj = lc_sum[j];
            vec4 mj = lc_moments[j];
            if (sj.w < 2.0 || lc_refine_buried(sj, mj)) continue;
            if (!lc_same_surface(t, p, nrm, ivec2(dx, dy), h)) continue;
            float diff = mj.x / sj.w - mean;
            float z2 = diff * diff / (u_filter_sigmas * u_filter_sigmas * (se2 + lc_mean_se2(sj, mj)));
            float w = exp(-0.5 * z2);
            pooled += w * sj;
            directional += w * vec4(lc_directions[j].xyz, mj.x);
        }
    return pooled;
}

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(t, ivec2(u_resolution)))) return;
    int i = imageLoad(u_texel_map, t).r;
    if (i < 0) return;
    vec4 sum = lc_sum[i];
    vec4 mom = lc_moments[i];
    vec4 directional = vec4(lc_directions[i].xyz, mom.x);
    lc_pooled[i] = sum.w > 0.0 && !lc_refine_closed(sum, mom) && !lc_refine_buried(sum, mom) ? lc_pool(t, sum, mom, i, directional) : sum;
    lc_pooled_directions[i] = directional;
}
