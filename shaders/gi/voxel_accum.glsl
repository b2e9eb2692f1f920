// The voxelizer's accumulation buffer: integer sums per voxel, so atomics
// give the same result in any order (deterministic voxels). Thirteen uints
// per voxel: albedo rgb (8-bit units), fragment count, normal xyz (signed,
// x127), emission rgb (x LC_EMISSION_SCALE), folded normal xyz (signed, x127:
// each normal flipped so its largest component is positive, so the two faces
// of a thin wall add up to the wall's axis instead of cancelling).
#ifndef LC_VOXEL_ACCUM_GLSL
#define LC_VOXEL_ACCUM_GLSL

const uint LC_ACCUM_STRIDE = 13u;
const float LC_EMISSION_SCALE = 256.0;

layout(std430, binding = 0) buffer VoxelAccum {
    uint u_accum[];
};

uniform int u_voxel_resolution;

uint lc_voxel_index(ivec3 v) {
    return uint(v.x + u_voxel_resolution * (v.y + u_voxel_resolution * v.z));
}

#endif
