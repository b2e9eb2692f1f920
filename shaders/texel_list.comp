// Compacts the texels to trace into a list and writes the indirect dispatch
// size, so the cone tracer's cost follows the number of texels, not the
// lightmap size. Here: every valid TSG texel (the "scene load" strategy).
layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 5) uniform sampler2D u_tsg_position;

layout(std430, binding = 1) buffer TexelList {
    uint u_dispatch[3];   // indirect dispatch: groups of 64 texels
    uint u_count;
    uint u_texels[];      // x | y << 16
};

uniform int u_resolution;
uniform int u_group_size;

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(t, ivec2(u_resolution)))) return;
    if (texelFetch(u_tsg_position, t, 0).w <= 0.0) return;
    uint slot = atomicAdd(u_count, 1u);
    u_texels[slot] = uint(t.x) | (uint(t.y) << 16);
    atomicMax(u_dispatch[0], (slot + uint(u_group_size)) / uint(u_group_size));
}
