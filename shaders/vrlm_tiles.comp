// VRLM marking, first pass: which tiles of surface texels the texel pass
// (vrlm_mark.comp) visits. VrlmMarker lists the candidates on the CPU: tiles
// it must visit (fill rows, a full trace) and tiles whose bounding sphere
// meets a camera's frustum, with those cameras' bits. This pass keeps a
// candidate of the second kind only if one of its cameras may see part of
// the tile: the tile's bounding box, projected into that camera's depth
// map, is not wholly behind the farthest depth the map holds over the
// pixels it covers (gi/depth_pyramid.h: at most 4x4 texels of one level).
// The test is conservative, so the texel pass marks what it would mark over
// every surface texel. Kept tiles are appended to u_visit, with the cameras
// that may see them; its header is the texel pass's indirect dispatch (rows
// of at most 32768 groups).
#include "gi/vrlm_cameras.glsl"

layout(local_size_x = 64) in;

struct TileBox {
    vec4 lo, hi;   // the tile's surface points' bounds (world)
};
layout(std430, binding = 4) readonly buffer TileBoxes {   // VrlmMarker::list_valid_texels, one per tile
    TileBox u_boxes[];
};
layout(std430, binding = 5) readonly buffer Candidates {
    uvec4 u_candidates[];   // first entry of the valid-texel list, texel count, flags, tile
};
layout(std430, binding = 3) buffer VisitedTiles {
    uint u_visit_dispatch[3];
    uint u_visit_count;
    uint u_visit_texels;
    uint u_visit_pad[3];
    uvec2 u_visit[];
};
layout(binding = 21) uniform sampler2DArray u_farthest;   // pyramid level k at level k - 1

uniform int u_candidate_count;
uniform ivec2 u_map_size;
uniform int u_pyramid_levels;

// flags: bits 0-7 the cameras whose frustum the tile meets, and
const uint LC_VISIT_ALWAYS = 256u;        // visited whatever the cameras see (fill rows, a full trace)
const uint LC_TEST_EVERY_CAMERA = 512u;   // no tile test: its texels test the cameras of bits 0-7 (culling off)
const uint LC_GROUPS_PER_ROW = 32768u;

ivec2 lc_level_texel(ivec2 pixel, int k) {
    return min(pixel >> k, max(u_map_size >> k, ivec2(1)) - 1);
}

float lc_farthest(int i, ivec2 texel, int k) {
    return k == 0 ? texelFetch(u_depth_maps, ivec3(texel, u_layer[i]), 0).r
                  : texelFetch(u_farthest, ivec3(texel, u_layer[i]), k - 1).r;
}

bool lc_tile_may_be_seen(int i, vec3 lo, vec3 hi) {
    vec2 uv_min = vec2(1e30), uv_max = vec2(-1e30);
    float d_min = 1e30;
    for (int c = 0; c < 8; ++c) {
        vec3 p = mix(lo, hi, vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1));
        vec4 clip = u_view_proj[i] * vec4(p, 1.0);
        if (clip.w <= 0.0) return true;   // the box reaches behind the eye: no bound
        vec2 uv = clip.xy / clip.w * 0.5 + 0.5;
        uv_min = min(uv_min, uv);
        uv_max = max(uv_max, uv);
        d_min = min(d_min, clip.w);
    }
    if (any(lessThan(uv_max, vec2(0.0))) || any(greaterThan(uv_min, vec2(1.0)))) return false;
    // The pixels the texels' lookups may land on, a pixel wider each side for rounding.
    ivec2 p0 = clamp(ivec2(floor(clamp(uv_min, -1.0, 2.0) * vec2(u_map_size))) - 1, ivec2(0), u_map_size - 1);
    ivec2 p1 = clamp(ivec2(floor(clamp(uv_max, -1.0, 2.0) * vec2(u_map_size))) + 1, ivec2(0), u_map_size - 1);
    int k = 0;
    while (k < u_pyramid_levels && any(greaterThan(lc_level_texel(p1, k) - lc_level_texel(p0, k), ivec2(3)))) ++k;
    ivec2 q0 = lc_level_texel(p0, k), q1 = lc_level_texel(p1, k);
    float farthest = 0.0;
    for (int y = q0.y; y <= q1.y; ++y)
        for (int x = q0.x; x <= q1.x; ++x) farthest = max(farthest, lc_farthest(i, ivec2(x, y), k));
    // Every texel of the tile lies at d >= d_min, and one is in view where
    // d (1 - slope) <= d_map + bias; a small margin for rounding.
    float d_map = lc_map_distance(i, farthest);
    return d_min * (1.0 - u_depth_slope) <= (d_map + u_depth_bias) * 1.0001;
}

void main() {
    uint n = gl_GlobalInvocationID.x;
    if (n >= uint(u_candidate_count)) return;
    uvec4 c = u_candidates[n];
    // The cameras that may see part of the tile: the texel pass tests only those.
    uint seen_by = (c.z & LC_TEST_EVERY_CAMERA) != 0u ? c.z & 255u : 0u;
    for (int i = 0; i < u_camera_count && (c.z & LC_TEST_EVERY_CAMERA) == 0u; ++i)
        if ((c.z & (1u << uint(i))) != 0u && lc_tile_may_be_seen(i, u_boxes[c.w].lo.xyz, u_boxes[c.w].hi.xyz))
            seen_by |= 1u << uint(i);
    if (seen_by == 0u && (c.z & LC_VISIT_ALWAYS) == 0u) return;
    uint slot = atomicAdd(u_visit_count, 1u);
    atomicAdd(u_visit_texels, c.y);
    u_visit[slot] = uvec2(c.x, c.y | (seen_by << 8));
    atomicMax(u_visit_dispatch[0], min(slot + 1u, LC_GROUPS_PER_ROW));
    atomicMax(u_visit_dispatch[1], slot / LC_GROUPS_PER_ROW + 1u);
}
