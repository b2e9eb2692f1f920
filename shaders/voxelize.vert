// Voxelization, vertex stage: world position to voxel units.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv0;

uniform vec3 u_grid_origin;
uniform float u_voxel_size;

out vec3 g_voxel;    // position in voxel units, [0, resolution]
out vec3 g_normal;
out vec2 g_uv0;

void main() {
    g_voxel = (a_position - u_grid_origin) / u_voxel_size;
    g_normal = a_normal;
    g_uv0 = a_uv0;
    gl_Position = vec4(0.0);
}
