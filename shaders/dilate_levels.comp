// Dilation's fill order, rebuilt only when the seed changed: a texel's level
// is the dilation step that fills it (0: it has a value; k: its nearest
// valued texel is k rings away; 255: not filled within the steps). Pass 0
// sets 0 / 255 from the seed; pass k gives level k to every unfilled texel
// with a neighbour of a lower level and appends it to the list, so the list
// holds the levels in order. In place: a neighbour that gets level k in the
// same pass reads as 255 or k, neither of which is below k. The last pass
// (u_pass = u_zero_pass) appends what stays at 255: dilation clears those.
layout(local_size_x = 8, local_size_y = 8) in;

layout(r8, binding = 3) uniform readonly image2D u_filled;
layout(r8ui, binding = 4) uniform uimage2D u_level;

layout(std430, binding = 2) buffer DilationCounts {
    uint u_changed;
    uint u_list_count;
};
layout(std430, binding = 3) writeonly buffer DilationList { uint u_list[]; };   // x | y << 16

uniform int u_resolution;
uniform int u_pass;
uniform int u_zero_pass;

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(t, ivec2(u_resolution)))) return;
    if (u_pass == 0) {
        imageStore(u_level, t, uvec4(imageLoad(u_filled, t).r > 0.5 ? 0u : 255u));
        return;
    }
    if (imageLoad(u_level, t).r != 255u) return;
    if (u_pass == u_zero_pass) {
        u_list[atomicAdd(u_list_count, 1u)] = uint(t.x) | (uint(t.y) << 16);
        return;
    }
    for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x) {
            ivec2 q = t + ivec2(x, y);
            if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, ivec2(u_resolution)))) continue;
            if (imageLoad(u_level, q).r < uint(u_pass)) {
                imageStore(u_level, t, uvec4(uint(u_pass)));
                u_list[atomicAdd(u_list_count, 1u)] = uint(t.x) | (uint(t.y) << 16);
                return;
            }
        }
}
