// Mean bounced radiance per voxel and side from the splatted sums: the front
// sides in z < resolution, the back sides in the upper half of the volume.
// Texel points lie on the surface, but the voxelizer widens every surface by
// half a voxel, so some opaque voxels hold no texel point. Those take the
// count-weighted mean of their 26 neighbours' sums of the same side: left at
// zero they would inject direct light only and every bounce would lose energy.
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

layout(std430, binding = 2) readonly buffer BounceAccum {
    uint u_bounce_accum[];   // 8 per voxel, see bounce_splat.comp
};
layout(rgba16f, binding = 0) uniform writeonly image3D u_bounce;

uniform int u_voxel_resolution;
uniform float u_scale;

uint accum_index(ivec3 v, uint side) {
    return uint(v.x + u_voxel_resolution * (v.y + u_voxel_resolution * v.z)) * 8u + side * 4u;
}

vec3 mean_bounce(ivec3 v, uint side) {
    uint i = accum_index(v, side);
    // Sums stay in float here: 27 voxels of up to 4096 texels overflow 32 bits.
    vec3 sum = vec3(u_bounce_accum[i], u_bounce_accum[i + 1u], u_bounce_accum[i + 2u]);
    float n = float(u_bounce_accum[i + 3u]);
    if (n == 0.0) {
        for (int z = -1; z <= 1; ++z)
            for (int y = -1; y <= 1; ++y)
                for (int x = -1; x <= 1; ++x) {
                    ivec3 w = v + ivec3(x, y, z);
                    if (any(lessThan(w, ivec3(0))) || any(greaterThanEqual(w, ivec3(u_voxel_resolution)))) continue;
                    uint j = accum_index(w, side);
                    sum += vec3(u_bounce_accum[j], u_bounce_accum[j + 1u], u_bounce_accum[j + 2u]);
                    n += float(u_bounce_accum[j + 3u]);
                }
    }
    return n > 0.0 ? min(sum / (u_scale * n), vec3(65000.0)) : vec3(0.0);
}

void main() {
    ivec3 v = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(v, ivec3(u_voxel_resolution)))) return;
    imageStore(u_bounce, v, vec4(mean_bounce(v, 0u), 0.0));
    imageStore(u_bounce, v + ivec3(0, 0, u_voxel_resolution), vec4(mean_bounce(v, 1u), 0.0));
}
