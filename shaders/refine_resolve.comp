// Progressive refinement, step 2 (gi/lightmap_refiner.h): the lightmap the
// clients get. Per valid texel, the cone-traced RGB and the mean of its n
// paths combined by inverse variance: the cone tracer's answer counts as
// u_vct_paths paths (its measured squared error over the path tracer's
// per-path variance), so the weight of the paths is n / (n + u_vct_paths).
// The weight depends on n only, not on the texel's own samples: a weight
// taken from each texel's sample variance favours texels whose samples
// happened to be low, which biased the blend low (measured: mean 0.976).
// A converged texel publishes its path-traced mean alone: the blend's share
// of the cone tracer's (mostly systematic) error would stay in it otherwise
// (measured: mean 0.979 of the reference at a 0.1 target); the step is at
// most about one target standard error. A stays the cone tracer's.
// An open texel's paths are its neighbours' pooled with its own
// (shaders/refine_pool.comp; the plain sums when pooling is off).
// A texel is written only when some channel moves by u_change_codes of the
// stream's 8-bit codes (u_change_codes = 0: always), so convergence does not
// turn into a trickle of frames; written texels are counted.
#include "gi/refine_state.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(std430, binding = 17) readonly buffer LcAccum { vec4 lc_sum[]; };
layout(std430, binding = 18) readonly buffer LcMoments { vec4 lc_moments[]; };
layout(std430, binding = 19) buffer LcResolveCount { uint lc_changed; };
layout(std430, binding = 20) readonly buffer LcPooled { vec4 lc_pooled[]; };   // RGB sum, weighted paths

layout(binding = 5) uniform sampler2D u_tsg_position;   // w = validity
layout(r32i, binding = 0) uniform readonly iimage2D u_texel_map;
layout(rgba16f, binding = 1) uniform readonly image2D u_vct;
layout(rgba16f, binding = 2) uniform image2D u_out;
// Which texels dilation replaces: the cone tracer's buried ones that have no
// path-traced value (a refined texel keeps its own, even where every cone
// started inside geometry: the paths know better).
layout(r8, binding = 3) uniform readonly image2D u_vct_buried;
layout(r8, binding = 4) uniform writeonly image2D u_replace;

uniform int u_resolution;
uniform float u_vct_paths;
uniform int u_blend;            // 0: the path-traced mean alone (diagnostics)
uniform float u_exposure;       // the stream's tone curve (streaming/lightmap_codec.h)
uniform float u_white;
uniform float u_change_codes;

vec4 lc_codes(vec4 v) {
    vec4 x = clamp(v, vec4(0.0), vec4(u_white));
    return 255.0 * log(vec4(1.0) + u_exposure * x) / log(1.0 + u_exposure * u_white);
}

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(t, ivec2(u_resolution)))) return;
    if (texelFetch(u_tsg_position, t, 0).w <= 0.0) return;   // padding: dilation fills it
    vec4 vct = imageLoad(u_vct, t);
    vec4 value = vct;
    bool refined = false;
    int i = imageLoad(u_texel_map, t).r;
    if (i >= 0) {
        vec4 sum = lc_sum[i];
        vec4 mom = lc_moments[i];
        float n = sum.w;
        // A texel both tracers call buried is left to dilation; one only the
        // paths call buried (near the rule's edge: on Sponza such texels
        // showed the cone tracer's 0.12 where the reference has 0) keeps
        // its path-traced value.
        bool vct_buried = imageLoad(u_vct_buried, t).r > 0.5;
        if (n > 0.0 && !(lc_refine_buried(sum, mom) && vct_buried)) {
            bool closed = lc_refine_closed(sum, mom);
            vec4 pooled = closed ? sum : lc_pooled[i];
            float weight = u_blend != 0 && !closed ? pooled.w / (pooled.w + u_vct_paths) : 1.0;
            value.rgb = mix(vct.rgb, pooled.rgb / pooled.w, weight);
            refined = true;
        }
    }
    imageStore(u_replace, t, vec4(!refined && imageLoad(u_vct_buried, t).r > 0.5 ? 1.0 : 0.0));
    if (any(isnan(value))) value = vct;
    value = clamp(value, vec4(0.0), vec4(65000.0));
    // What the RGBA16F texel will hold, so an unchanged value compares equal.
    value = vec4(unpackHalf2x16(packHalf2x16(value.rg)), unpackHalf2x16(packHalf2x16(value.ba)));
    vec4 old = imageLoad(u_out, t);
    vec4 moved = abs(lc_codes(value) - lc_codes(old));
    if (u_change_codes > 0.0 && max(max(moved.r, moved.g), max(moved.b, moved.a)) < u_change_codes) return;
    if (value == old) return;
    imageStore(u_out, t, value);
    atomicAdd(lc_changed, 1u);
}
