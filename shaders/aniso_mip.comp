// One level of the anisotropic radiance mips. For each of the six travel
// directions, pairs of child voxels along that axis are composited front to
// back (the child a cone enters first hides the one behind it), then the
// four composited pairs are averaged. A cone coming from one side of a wall
// then sees that side, not the mean of both: this is what keeps light from
// leaking through walls at coarse levels. Built from the base level, each
// voxel shows a travel direction the side of its surface facing it (front or
// back radiance, see inject_light.comp), so a thin wall lit on one side is
// dark when seen from the other. The two directions of an axis share one
// texture, side by side along that axis (gi/light_injection.h, AnisoLayout):
// -axis starts u_negative_offset texels in at the level written.
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

layout(binding = 10) uniform sampler3D u_src[3];   // previous level per axis (all = the base at level 1)
layout(binding = 16) uniform sampler3D u_base_back;   // the base's back-side radiance
layout(binding = 17) uniform sampler3D u_side_axis;   // the voxels' side axes (xyz)
layout(rgba16f, binding = 0) uniform writeonly image3D u_dst_x;
layout(rgba16f, binding = 1) uniform writeonly image3D u_dst_y;
layout(rgba16f, binding = 2) uniform writeonly image3D u_dst_z;

uniform int u_size;                  // output voxels per edge (one direction)
uniform int u_src_level;             // level to read in u_src
uniform int u_from_base;             // 1: u_src is the base level (front side), pick a side per voxel
uniform int u_negative_offset;       // where -axis starts in the written level
uniform int u_src_negative_offset;   // and in the level read

#include "gi/voxel_sides.glsl"

const vec3 LC_TRAVEL[6] = vec3[6](vec3(1, 0, 0), vec3(-1, 0, 0), vec3(0, 1, 0), vec3(0, -1, 0), vec3(0, 0, 1), vec3(0, 0, -1));

// One child voxel as a cone travelling along direction `dir` sees it.
vec4 child(int dir, ivec3 v) {
    if (u_from_base == 1) {
        vec4 front = texelFetch(u_src[0], v, 0);
        vec4 axis = texelFetch(u_side_axis, v, 0);
        vec4 seen = lc_facing_side(front, texelFetch(u_base_back, v, 0).rgb, axis, LC_TRAVEL[dir]);
        return seen * lc_edge_on_coverage(u_side_axis, v, axis, LC_TRAVEL[dir]);
    }
    int axis = dir / 2;
    if ((dir & 1) == 1) v[axis] += u_src_negative_offset;
    if (axis == 0) return texelFetch(u_src[0], v, u_src_level);
    if (axis == 1) return texelFetch(u_src[1], v, u_src_level);
    return texelFetch(u_src[2], v, u_src_level);
}

vec4 over(vec4 front, vec4 back) {
    return vec4(front.rgb + (1.0 - front.a) * back.rgb, front.a + (1.0 - front.a) * back.a);
}

// Composite along `axis`; `positive`: the cone travels towards +axis, so the
// child with the smaller coordinate is in front.
vec4 reduce(int dir, ivec3 base, int axis, bool positive) {
    vec4 sum = vec4(0.0);
    for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) {
            ivec3 lo = base, hi = base;
            int u = (axis + 1) % 3, v = (axis + 2) % 3;
            lo[u] += a; lo[v] += b;
            hi = lo;
            hi[axis] += 1;
            vec4 c0 = child(dir, lo), c1 = child(dir, hi);
            sum += positive ? over(c0, c1) : over(c1, c0);
        }
    return sum * 0.25;
}

void main() {
    ivec3 o = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(o, ivec3(u_size)))) return;
    ivec3 base = o * 2;
    imageStore(u_dst_x, o, reduce(0, base, 0, true));
    imageStore(u_dst_x, o + ivec3(u_negative_offset, 0, 0), reduce(1, base, 0, false));
    imageStore(u_dst_y, o, reduce(2, base, 1, true));
    imageStore(u_dst_y, o + ivec3(0, u_negative_offset, 0), reduce(3, base, 1, false));
    imageStore(u_dst_z, o, reduce(4, base, 2, true));
    imageStore(u_dst_z, o + ivec3(0, 0, u_negative_offset), reduce(5, base, 2, false));
}
