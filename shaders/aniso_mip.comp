// One level of the anisotropic radiance mips. For each of the six travel
// directions, pairs of child voxels along that axis are composited front to
// back (the child a cone enters first hides the one behind it), then the
// four composited pairs are averaged. A cone coming from one side of a wall
// then sees that side, not the mean of both: this is what keeps light from
// leaking through walls at coarse levels.
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

layout(binding = 10) uniform sampler3D u_src[6];   // previous level per direction (all = the base at level 1)
layout(rgba16f, binding = 0) uniform writeonly image3D u_dst_px;
layout(rgba16f, binding = 1) uniform writeonly image3D u_dst_nx;
layout(rgba16f, binding = 2) uniform writeonly image3D u_dst_py;
layout(rgba16f, binding = 3) uniform writeonly image3D u_dst_ny;
layout(rgba16f, binding = 4) uniform writeonly image3D u_dst_pz;
layout(rgba16f, binding = 5) uniform writeonly image3D u_dst_nz;

uniform int u_size;        // output voxels per edge
uniform int u_src_level;   // level to read in u_src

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
            vec4 c0, c1;
            if (dir == 0) { c0 = texelFetch(u_src[0], lo, u_src_level); c1 = texelFetch(u_src[0], hi, u_src_level); }
            else if (dir == 1) { c0 = texelFetch(u_src[1], lo, u_src_level); c1 = texelFetch(u_src[1], hi, u_src_level); }
            else if (dir == 2) { c0 = texelFetch(u_src[2], lo, u_src_level); c1 = texelFetch(u_src[2], hi, u_src_level); }
            else if (dir == 3) { c0 = texelFetch(u_src[3], lo, u_src_level); c1 = texelFetch(u_src[3], hi, u_src_level); }
            else if (dir == 4) { c0 = texelFetch(u_src[4], lo, u_src_level); c1 = texelFetch(u_src[4], hi, u_src_level); }
            else { c0 = texelFetch(u_src[5], lo, u_src_level); c1 = texelFetch(u_src[5], hi, u_src_level); }
            sum += positive ? over(c0, c1) : over(c1, c0);
        }
    return sum * 0.25;
}

void main() {
    ivec3 o = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(o, ivec3(u_size)))) return;
    ivec3 base = o * 2;
    imageStore(u_dst_px, o, reduce(0, base, 0, true));
    imageStore(u_dst_nx, o, reduce(1, base, 0, false));
    imageStore(u_dst_py, o, reduce(2, base, 1, true));
    imageStore(u_dst_ny, o, reduce(3, base, 1, false));
    imageStore(u_dst_pz, o, reduce(4, base, 2, true));
    imageStore(u_dst_nz, o, reduce(5, base, 2, false));
}
