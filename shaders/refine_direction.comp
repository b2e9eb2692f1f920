// Progressive refinement, directional specular (gi/lightmap_refiner.h): the
// gradient u the clients get beside the refined RGB, as RGB is blended
// (shaders/refine_resolve.comp): the cone tracer's u and the gradient of the
// texel's paths' linear fit by inverse variance, the cone tracer's counting as
// u_vct_paths paths (its measured squared error against the paths' fit over
// the fit's per-path variance, which is far larger than the luminance's:
// along the normal about 18 times its squared relative spread), so the
// weight of the paths is n / (n + u_vct_paths); a converged texel publishes
// its paths' gradient alone. An open texel's paths are its neighbours' pooled
// with its own, as for RGB (refine_pool.comp). Runs after refine_resolve.comp, whose texels to replace it shares
// with dilation. Changed texels (by u_change_codes of the stream's direction
// codes) are counted.
#include "common/indirect.glsl"   // LC_DIRECTION_RANGE
#include "gi/directional_fit.glsl"
#include "gi/refine_state.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(std430, binding = 15) readonly buffer LcTexels { vec4 lc_texels[]; };   // origin + packed, normal + 0
layout(std430, binding = 17) readonly buffer LcAccum { vec4 lc_sum[]; };
layout(std430, binding = 18) readonly buffer LcMoments { vec4 lc_moments[]; };
layout(std430, binding = 19) buffer LcResolveCount { uint lc_changed; };
layout(std430, binding = 21) readonly buffer LcDirections { vec4 lc_directions[]; };
layout(std430, binding = 20) readonly buffer LcPooled { vec4 lc_pooled[]; };   // RGB sum, weighted paths
layout(std430, binding = 22) readonly buffer LcPooledDirections { vec4 lc_pooled_directions[]; };   // moment, sum Y

layout(binding = 5) uniform sampler2D u_tsg_position;   // w = validity
layout(r32i, binding = 0) uniform readonly iimage2D u_texel_map;
layout(rgba16f, binding = 1) uniform readonly image2D u_vct_direction;
layout(rgba16f, binding = 2) uniform image2D u_out;

uniform int u_resolution;
uniform float u_vct_paths;
uniform int u_blend;            // 0: the paths' gradient alone (diagnostics)
uniform int u_pooled;           // 0: pooling is off (bindings 20 and 22 are not written)
uniform float u_change_codes;

// gi/gpu_path_tracer.h directional_gradient: the fit's gradient over E[Y].
vec3 lc_path_gradient(vec3 y_dir, float sum_y, vec3 n) {
    if (!(sum_y > 0.0)) return vec3(0.0);
    return clamp(lc_gradient_fit(y_dir, n) / sum_y, vec3(-LC_DIRECTION_RANGE), vec3(LC_DIRECTION_RANGE));
}

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(t, ivec2(u_resolution)))) return;
    if (texelFetch(u_tsg_position, t, 0).w <= 0.0) return;   // padding: dilation fills it
    vec4 value = imageLoad(u_vct_direction, t);
    int i = imageLoad(u_texel_map, t).r;
    if (i >= 0) {
        vec4 sum = lc_sum[i];
        vec4 mom = lc_moments[i];
        float n = sum.w;
        if (n > 0.0 && !lc_refine_buried(sum, mom)) {
            bool closed = lc_refine_closed(sum, mom);
            bool pooled = u_pooled != 0 && !closed;
            vec4 moment = pooled ? lc_pooled_directions[i] : vec4(lc_directions[i].xyz, mom.x);
            float paths = pooled ? lc_pooled[i].w : n;
            float weight = u_blend != 0 && !closed ? paths / (paths + u_vct_paths) : 1.0;
            value.xyz = mix(value.xyz, lc_path_gradient(moment.xyz, moment.w, lc_texels[2 * i + 1].xyz), weight);
        }
    }
    if (any(isnan(value))) value = imageLoad(u_vct_direction, t);
    value = vec4(unpackHalf2x16(packHalf2x16(value.xy)), unpackHalf2x16(packHalf2x16(value.zw)));
    vec4 old = imageLoad(u_out, t);
    vec3 moved = abs(value.xyz - old.xyz) * (127.0 / LC_DIRECTION_RANGE);
    if (u_change_codes > 0.0 && max(moved.x, max(moved.y, moved.z)) < u_change_codes) return;
    if (value == old) return;
    imageStore(u_out, t, value);
    atomicAdd(lc_changed, 1u);
}
