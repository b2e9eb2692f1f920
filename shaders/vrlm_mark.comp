// VRLM marking: writes the Markmap (R8UI; bit 0 = needs specular, bit 1 =
// needs diffuse) for every valid texel, and appends each marked one to the
// cone tracer's texel list, whose header is the indirect dispatch (so the
// tracer's cost follows the marked count, and no pass sweeps the Markmap).
// It runs over the list of valid texels (the TSG's surface texels, listed
// once per TSG, in 8x8 tiles), not the whole lightmap. A valid texel is visible when its
// surface point projects inside one of the cameras
// and its distance is within the threshold of that camera's depth map (up to
// 8 cameras: the current and predicted ones of every client):
//   d <= d_map + u_depth_bias + d * u_depth_slope
// (the slope covers a few depth-map pixels of surface at distance d).
// A run that tests cameras also records visibility itself in u_in_view (what
// the server streams at once while a light change settles).
#define LC_TEXEL_LIST_ACCESS
#include "gi/texel_list.glsl"

layout(local_size_x = 64) in;

layout(std430, binding = 2) readonly buffer ValidTexels {   // VrlmMarker::list_valid_texels
    uint u_valid_count;
    uint u_valid[];   // x | y << 16
};

layout(binding = 5) uniform sampler2D u_tsg_position;
layout(binding = 20) uniform sampler2DArray u_depth_maps;   // [0,1] depth; camera i's is layer u_layer[i]
layout(r8ui, binding = 0) uniform writeonly uimage2D u_markmap;
layout(r8ui, binding = 1) uniform readonly uimage2D u_stale;      // 1 = diffuse out of date
layout(r8ui, binding = 2) uniform writeonly uimage2D u_in_view;   // 1 = a camera sees it (written when they are tested)

uniform int u_camera_count;
uniform mat4 u_view_proj[8];
uniform vec2 u_near_far[8];
uniform int u_layer[8];          // VrlmMarker keeps maps of earlier runs, so camera i's layer is not i
uniform float u_depth_bias;
uniform float u_depth_slope;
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
    float n = u_near_far[i].x, f = u_near_far[i].y;
    float d_map = n * f / (f - stored * (f - n));   // [0,1] depth back to view distance
    float d = clip.w;
    return d <= d_map + u_depth_bias + d * u_depth_slope;
}

void main() {
    if (gl_GlobalInvocationID.x >= u_valid_count) return;
    uint entry = u_valid[gl_GlobalInvocationID.x];
    ivec2 t = ivec2(entry & 0xffffu, entry >> 16);
    vec4 pos = texelFetch(u_tsg_position, t, 0);
    bool visible = false;
    for (int i = 0; i < u_camera_count && !visible; ++i) visible = visible_in(i, pos.xyz);
    if (u_camera_count > 0) imageStore(u_in_view, t, uvec4(visible ? 1u : 0u));
    uint mark = 0u;
    if (u_all == 1) {
        mark = 3u;
    } else {
        bool stale = imageLoad(u_stale, t).r != 0u;
        if (visible && u_visible_specular == 1) mark |= 1u;
        if (visible && u_visible_diffuse == 1 && stale) mark |= 2u;
        if (stale && t.y >= u_fill_rows.x && t.y < u_fill_rows.y) mark |= 2u;
    }
    imageStore(u_markmap, t, uvec4(mark));
    if (mark == 0u) return;
    uint parts = ((mark & 2u) != 0u ? 1u : 0u) | ((mark & 1u) != 0u ? 2u : 0u);
    uint slot = atomicAdd(u_count, 1u);
    if ((parts & 1u) != 0u) atomicAdd(u_count_diffuse, 1u);
    if ((parts & 2u) != 0u) atomicAdd(u_count_specular, 1u);
    u_texels[slot] = lc_pack_texel(t, parts);
    atomicMax(u_dispatch[0], (slot + 64u) / 64u);
}
