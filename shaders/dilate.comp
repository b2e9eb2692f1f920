// One dilation level over its listed texels (dilate_levels.comp), in place:
// each takes the mean of its 8 neighbours of lower levels, which earlier
// levels made final, so bilinear sampling at chart edges never blends in
// empty padding. Only the padding is touched, never the whole lightmap.
// u_level_of_list 0 marks the zero list: texels no step fills (flagged ones
// with no valued texel within the steps, and texels of no chart), cleared.
layout(local_size_x = 64) in;

layout(rgba16f, binding = 0) uniform image2D u_lightmap;
layout(r8ui, binding = 4) uniform readonly uimage2D u_level;
layout(std430, binding = 3) readonly buffer DilationList { uint u_list[]; };

uniform int u_resolution;
uniform uint u_first, u_count;
uniform uint u_level_of_list;

void main() {
    if (gl_GlobalInvocationID.x >= u_count) return;
    uint entry = u_list[u_first + gl_GlobalInvocationID.x];
    ivec2 t = ivec2(entry & 0xffffu, entry >> 16);
    if (u_level_of_list == 0u) {
        imageStore(u_lightmap, t, vec4(0.0));
        return;
    }
    vec4 sum = vec4(0.0);
    float n = 0.0;
    for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x) {
            ivec2 q = t + ivec2(x, y);
            if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, ivec2(u_resolution)))) continue;
            if (imageLoad(u_level, q).r < u_level_of_list) {
                sum += imageLoad(u_lightmap, q);
                n += 1.0;
            }
        }
    imageStore(u_lightmap, t, sum / n);   // n >= 1: a listed texel has a lower neighbour
}
