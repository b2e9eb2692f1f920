// Lists the TSG's surface texels (position.w > 0) once per TSG, so the passes
// that visit every surface texel each frame (marking) skip the empty atlas.
layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 5) uniform sampler2D u_tsg_position;
layout(std430, binding = 2) buffer ValidTexels {
    uint u_valid_count;
    uint u_valid[];   // x | y << 16
};

uniform int u_resolution;

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(t, ivec2(u_resolution)))) return;
    if (texelFetch(u_tsg_position, t, 0).w > 0.0) u_valid[atomicAdd(u_valid_count, 1u)] = uint(t.x) | (uint(t.y) << 16);
}
