// One level of the farthest-depth pyramid (gi/depth_pyramid.h): each texel
// takes the largest depth of the 2x2 texels below it, and the last texel of
// a row (column) also the odd one left over when the level below is odd.
layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 20) uniform sampler2DArray u_depth_maps;       // level 1 reads the map itself
layout(r32f, binding = 0) uniform readonly image2DArray u_below;   // level k - 1 (k > 1)
layout(r32f, binding = 1) uniform writeonly image2DArray u_level;

uniform int u_layer;
uniform int u_from_map;
uniform ivec2 u_source_size;
uniform ivec2 u_size;

float below(ivec2 p) {
    return u_from_map == 1 ? texelFetch(u_depth_maps, ivec3(p, u_layer), 0).r
                           : imageLoad(u_below, ivec3(p, u_layer)).r;
}

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(t, u_size))) return;
    // The pixels of the level below this texel covers: 2t and 2t + 1, to the
    // edge for the last texel (clamped where the level below is 1 wide).
    ivec2 first = min(2 * t, u_source_size - 1);
    ivec2 last = min(mix(2 * t + 1, u_source_size - 1, equal(t, u_size - 1)), u_source_size - 1);
    float farthest = 0.0;
    for (int y = first.y; y <= last.y; ++y)
        for (int x = first.x; x <= last.x; ++x) farthest = max(farthest, below(ivec2(x, y)));
    imageStore(u_level, ivec3(t, u_layer), vec4(farthest));
}
