// VRLM marking: writes the Markmap (R8UI; bit 0 = needs specular, bit 1 =
// needs diffuse) for every texel. A valid texel is visible when its surface
// point projects inside one of the cameras
// and its distance is within the threshold of that camera's depth map (up to
// 8 cameras: the current and predicted ones of every client):
//   d <= d_map + u_depth_bias + d * u_depth_slope
// (the slope covers a few depth-map pixels of surface at distance d).
layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 5) uniform sampler2D u_tsg_position;
layout(binding = 20) uniform sampler2DArray u_depth_maps;   // one layer per camera, [0,1] depth
layout(r8ui, binding = 0) uniform writeonly uimage2D u_markmap;
layout(r8ui, binding = 1) uniform readonly uimage2D u_stale;      // 1 = diffuse out of date

uniform int u_resolution;
uniform int u_camera_count;
uniform mat4 u_view_proj[8];
uniform vec2 u_near_far[8];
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
    float stored = texture(u_depth_maps, vec3(ndc.xy * 0.5 + 0.5, float(i))).r;
    float n = u_near_far[i].x, f = u_near_far[i].y;
    float d_map = n * f / (f - stored * (f - n));   // [0,1] depth back to view distance
    float d = clip.w;
    return d <= d_map + u_depth_bias + d * u_depth_slope;
}

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(t, ivec2(u_resolution)))) return;
    vec4 pos = texelFetch(u_tsg_position, t, 0);
    uint mark = 0u;
    if (pos.w > 0.0) {
        if (u_all == 1) {
            mark = 3u;
        } else {
            bool stale = imageLoad(u_stale, t).r != 0u;
            bool visible = false;
            for (int i = 0; i < u_camera_count && !visible; ++i) visible = visible_in(i, pos.xyz);
            if (visible && u_visible_specular == 1) mark |= 1u;
            if (visible && u_visible_diffuse == 1 && stale) mark |= 2u;
            if (stale && t.y >= u_fill_rows.x && t.y < u_fill_rows.y) mark |= 2u;
        }
    }
    imageStore(u_markmap, t, uvec4(mark));
}
