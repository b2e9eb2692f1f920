// Progressive refinement, step 1 (gi/lightmap_refiner.h): sorts the texels
// still open into three priority segments of the work buffer: visible (the
// last VRLM marking), then those with fewer than u_min_paths (fresh after a
// light change), then the rest. A texel closes when its standard error is
// within the target (relative to its luminance or the floor), when it is
// buried (most first hits on back faces), or at the path cap.
#include "gi/refine_state.glsl"

layout(local_size_x = 64) in;

layout(std430, binding = 15) readonly buffer LcTexels { vec4 lc_texels[]; };
layout(std430, binding = 16) writeonly buffer LcWork { uint lc_work[]; };
layout(std430, binding = 17) readonly buffer LcAccum { vec4 lc_sum[]; };
layout(std430, binding = 18) readonly buffer LcMoments { vec4 lc_moments[]; };
layout(std430, binding = 19) buffer LcListCounts { uint lc_counts[4]; };   // segments 0..2, closed
layout(r8ui, binding = 0) uniform readonly uimage2D u_visible;             // non-zero: seen by a client

uniform uint u_texels;
uniform int u_has_visible;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= u_texels) return;
    vec4 sum = lc_sum[i];
    vec4 mom = lc_moments[i];
    float n = sum.w;
    if (lc_refine_closed(sum, mom)) {
        atomicAdd(lc_counts[3], 1u);
        return;
    }
    uint xy = floatBitsToUint(lc_texels[2u * i].w);
    ivec2 t = ivec2(xy & 0xffffu, xy >> 16);
    uint segment = u_has_visible != 0 && imageLoad(u_visible, t).r != 0u ? 0u : (n < u_min_paths ? 1u : 2u);
    uint slot = atomicAdd(lc_counts[segment], 1u);
    lc_work[segment * u_texels + slot] = i;
}
