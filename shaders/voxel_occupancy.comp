// Where the voxels hold matter, for cone tracing's empty-space skipping
// (gi/cone_trace.glsl, lc_may_hold_matter): 1 where a cell holds a voxel
// with opacity, else 0. Level j is the grid's level j + 1 (cells of 2^(j+1)
// voxels), laid out as one direction of the anisotropic mips, so a filtered
// fetch here weighs the very cells a cone's sample filters there. Level 0 is
// built from the voxels, each later level from the previous one.
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

layout(binding = 10) uniform sampler3D u_albedo_opacity;   // the voxels (level 0)
layout(binding = 11) uniform sampler3D u_previous;         // this volume (later levels)
layout(r16f, binding = 0) uniform writeonly image3D u_out;  // the level written

uniform int u_level;   // the level written
uniform int u_size;    // its cells per edge

void main() {
    ivec3 c = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(c, ivec3(u_size)))) return;
    bool hit = false;
    for (int i = 0; i < 8; ++i) {
        ivec3 child = c * 2 + ivec3(i & 1, (i >> 1) & 1, i >> 2);
        hit = hit || (u_level == 0 ? texelFetch(u_albedo_opacity, child, 0).a : texelFetch(u_previous, child, u_level - 1).r) > 0.0;
    }
    imageStore(u_out, c, vec4(hit ? 1.0 : 0.0));
}
