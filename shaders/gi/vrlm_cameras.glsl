// The cameras a VRLM marking tests (gi/vrlm_marker.h) and their depth maps:
// a surface point at view distance d is in view of camera i where it
// projects inside the camera and
//   d <= d_map + u_depth_bias + d * u_depth_slope
// (the slope covers a few depth-map pixels of surface at distance d).
// Shared by the tile pass (vrlm_tiles.comp) and the texel pass (vrlm_mark.comp).
#ifndef LC_VRLM_CAMERAS_GLSL
#define LC_VRLM_CAMERAS_GLSL

layout(binding = 20) uniform sampler2DArray u_depth_maps;   // [0,1] depth; camera i's is layer u_layer[i]

uniform int u_camera_count;
uniform mat4 u_view_proj[8];
uniform vec2 u_near_far[8];
uniform int u_layer[8];          // VrlmMarker keeps maps of earlier runs, so camera i's layer is not i
uniform float u_depth_bias;
uniform float u_depth_slope;

// A stored [0,1] depth of camera i's map back to view distance.
float lc_map_distance(int i, float stored) {
    float n = u_near_far[i].x, f = u_near_far[i].y;
    return n * f / (f - stored * (f - n));
}

// Whether something at view distance d (clip w) is in front of, or within
// the threshold of, what the map holds at that pixel (d_map).
bool lc_within_map(float d, float d_map) {
    return d <= d_map + u_depth_bias + d * u_depth_slope;
}

#endif
