// VRLM marking: writes the Markmap (R8UI; bit 0 = needs specular, bit 1 =
// needs diffuse) for every valid texel, and appends each marked one to the
// cone tracer's texel list, whose header is the indirect dispatch (so the
// tracer's cost follows the marked count, and no pass sweeps the Markmap).
// It runs over the list of valid texels (the TSG's surface texels, listed
// once per TSG, in 8x8 tiles), not the whole lightmap, one work group per
// tile, and only over the tiles vrlm_tiles.comp kept (those that may need a
// mark; VrlmMarker cleared the Markmap first). A valid texel is visible when
// one of the cameras (up to 8: the current and predicted ones of every
// client) sees it by its depth map (gi/vrlm_cameras.glsl); only the cameras
// the tile pass found may see its tile are tested.
// A run that tests cameras also records visibility itself in u_in_view (what
// the server streams at once while a light change settles).
#define LC_TEXEL_LIST_ACCESS
#include "gi/texel_list.glsl"
#include "gi/vrlm_cameras.glsl"

layout(local_size_x = 64) in;

layout(std430, binding = 2) readonly buffer ValidTexels {   // VrlmMarker::list_valid_texels
    uint u_valid_count;
    uint u_valid[];   // x | y << 16
};
layout(std430, binding = 3) readonly buffer VisitedTiles {   // written by vrlm_tiles.comp
    uint u_visit_dispatch[3];
    uint u_visit_count;
    uint u_visit_texels;
    uint u_visit_pad[3];
    uvec2 u_visit[];   // first entry of u_valid; texel count (bits 0-7), the cameras that may see the tile (bits 8-15)
};

layout(binding = 5) uniform sampler2D u_tsg_position;
layout(r8ui, binding = 0) uniform writeonly uimage2D u_markmap;   // cleared by VrlmMarker: only marks are stored
layout(r8ui, binding = 1) uniform readonly uimage2D u_stale;      // 1 = diffuse out of date
layout(r8ui, binding = 2) uniform writeonly uimage2D u_in_view;   // 1 = a camera sees it (cleared when they are tested)

uniform int u_all;               // mark every valid texel for both parts (scene load)
uniform int u_visible_diffuse;   // visible stale texels need diffuse
uniform int u_visible_specular;  // visible texels need specular
uniform ivec2 u_fill_rows;       // stale texels in rows [x, y) need diffuse

bool visible_in(int i, vec3 p) {
    vec4 clip = u_view_proj[i] * vec4(p, 1.0);
    if (clip.w <= 0.0) return false;
    vec3 ndc = clip.xyz / clip.w;
    if (any(lessThan(ndc, vec3(-1.0))) || any(greaterThan(ndc, vec3(1.0)))) return false;
    float stored = texture(u_depth_maps, vec3(ndc.xy * 0.5 + 0.5, float(u_layer[i]))).r;
    return lc_within_map(clip.w, lc_map_distance(i, stored));
}

void main() {
    uint group = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
    if (group >= u_visit_count) return;
    uvec2 tile = u_visit[group];
    if (gl_LocalInvocationIndex >= (tile.y & 255u)) return;
    uint entry = u_valid[tile.x + gl_LocalInvocationIndex];
    ivec2 t = ivec2(entry & 0xffffu, entry >> 16);
    vec4 pos = texelFetch(u_tsg_position, t, 0);
    bool visible = false;
    uint cameras = tile.y >> 8;   // the others cannot see this tile
    for (int i = 0; i < u_camera_count && !visible; ++i)
        if ((cameras & (1u << uint(i))) != 0u) visible = visible_in(i, pos.xyz);
    // VrlmMarker cleared both images, so only what is set is stored.
    if (visible) imageStore(u_in_view, t, uvec4(1u));
    uint mark = 0u;
    if (u_all == 1) {
        mark = 3u;
    } else {
        if (visible && u_visible_specular == 1) mark |= 1u;
        bool may_need_diffuse = (visible && u_visible_diffuse == 1) || (t.y >= u_fill_rows.x && t.y < u_fill_rows.y);
        if (may_need_diffuse && imageLoad(u_stale, t).r != 0u) mark |= 2u;
    }
    if (mark == 0u) return;
    imageStore(u_markmap, t, uvec4(mark));
    uint parts = ((mark & 2u) != 0u ? 1u : 0u) | ((mark & 1u) != 0u ? 2u : 0u);
    uint slot = atomicAdd(u_count, 1u);
    if ((parts & 1u) != 0u) atomicAdd(u_count_diffuse, 1u);
    if ((parts & 2u) != 0u) atomicAdd(u_count_specular, 1u);
    u_texels[slot] = lc_pack_texel(t, parts);
    atomicMax(u_dispatch[0], (slot + 64u) / 64u);
}
