// Voxelization, geometry stage: project each triangle along the axis its
// normal is closest to (the largest projected area, so no triangle is lost
// between voxel rows) and expand it conservatively.
#include "conservative.glsl"

layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;

in vec3 g_voxel[];
in vec3 g_normal[];
in vec2 g_uv0[];

uniform int u_voxel_resolution;

out vec3 f_voxel;            // voxel-space position (extrapolated past the edges)
out vec2 f_uv0;
flat out vec3 f_normal;      // face normal
flat out int f_axis;         // 0 x, 1 y, 2 z: the projection axis
flat out vec4 f_bounds;      // projected bounding box grown by half a voxel
flat out vec2 f_depth_range; // the triangle's extent along the axis

vec2 project(vec3 v, int axis) { return axis == 0 ? v.yz : (axis == 1 ? v.zx : v.xy); }

void main() {
    vec3 face = cross(g_voxel[1] - g_voxel[0], g_voxel[2] - g_voxel[0]);
    // On the vertex normals' side, as the TSG and the reference tracer orient
    // surfaces: the voxel's front side must be the side its texels face.
    if (dot(face, g_normal[0] + g_normal[1] + g_normal[2]) < 0.0) face = -face;
    vec3 a = abs(face);
    int axis = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
    vec2 p[3];
    for (int i = 0; i < 3; ++i) p[i] = project(g_voxel[i], axis);
    vec2 q[3];
    lc_expand_triangle(p, q);
    // The expanded corners as barycentric combinations of the originals, so
    // every attribute extrapolates consistently.
    vec2 e1 = p[1] - p[0], e2 = p[2] - p[0];
    float det = e1.x * e2.y - e2.x * e1.y;
    float res = float(u_voxel_resolution);
    float d0 = g_voxel[0][axis], d1 = g_voxel[1][axis], d2 = g_voxel[2][axis];
    for (int i = 0; i < 3; ++i) {
        vec2 r = q[i] - p[0];
        float v = abs(det) > 1e-20 ? (r.x * e2.y - e2.x * r.y) / det : 0.0;
        float w = abs(det) > 1e-20 ? (e1.x * r.y - r.x * e1.y) / det : 0.0;
        float u = 1.0 - v - w;
        f_voxel = u * g_voxel[0] + v * g_voxel[1] + w * g_voxel[2];
        f_uv0 = u * g_uv0[0] + v * g_uv0[1] + w * g_uv0[2];
        f_normal = normalize(face);
        f_axis = axis;
        f_bounds = vec4(min(min(p[0], p[1]), p[2]) - 0.5, max(max(p[0], p[1]), p[2]) + 0.5);
        f_depth_range = vec2(min(min(d0, d1), d2), max(max(d0, d1), d2));
        gl_Position = vec4(q[i] / res * 2.0 - 1.0, 0.0, 1.0);
        EmitVertex();
    }
    EndPrimitive();
}
