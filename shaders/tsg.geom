// Texture-space G-buffer, geometry stage: conservative coverage in lightmap
// space, and the whole triangle passed flat so the fragment stage can find
// the surface point of each texel exactly.
#include "conservative.glsl"

layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;

in vec3 g_world[];
in vec3 g_normal[];
in vec2 g_uv0[];
in vec2 g_uv1[];

uniform float u_resolution;   // lightmap texels per edge

flat out vec3 f_world[3];
flat out vec3 f_normal[3];
flat out vec2 f_uv0[3];
flat out vec2 f_uv1[3];      // in texels
flat out vec4 f_bounds;      // texel-space bounding box grown by half a texel

void main() {
    vec2 p[3];
    for (int i = 0; i < 3; ++i) p[i] = g_uv1[i] * u_resolution;
    vec2 q[3];
    lc_expand_triangle(p, q);
    vec2 lo = min(min(p[0], p[1]), p[2]) - 0.5, hi = max(max(p[0], p[1]), p[2]) + 0.5;
    for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) {
            f_world[k] = g_world[k];
            f_normal[k] = g_normal[k];
            f_uv0[k] = g_uv0[k];
            f_uv1[k] = p[k];
        }
        f_bounds = vec4(lo, hi);
        gl_Position = vec4(q[i] / u_resolution * 2.0 - 1.0, 0.0, 1.0);
        EmitVertex();
    }
    EndPrimitive();
}
