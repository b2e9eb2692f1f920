// Turns the voxelizer's integer sums into the voxel volumes: albedo with
// opacity, normal, emission. An empty voxel is fully transparent.
//
// The normal volume's xyz is the voxel's *side axis*: the mean normal, or,
// where opposite faces cancel it (a wall thinner than a voxel, w < 0.3), the
// mean folded normal, i.e. the wall's axis. Light injection keeps one
// radiance per side of that axis, so a thin wall lit on one side stays dark
// on the other.
#include "gi/voxel_accum.glsl"
#include "gi/voxel_sides.glsl"

layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

layout(rgba8, binding = 0) uniform writeonly image3D u_albedo_opacity;
layout(rgba16f, binding = 1) uniform writeonly image3D u_normal;
layout(rgba16f, binding = 2) uniform writeonly image3D u_emission;

void main() {
    ivec3 v = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(v, ivec3(u_voxel_resolution)))) return;
    uint i = lc_voxel_index(v) * LC_ACCUM_STRIDE;
    uint count = u_accum[i + 3u];
    if (count == 0u) {
        imageStore(u_albedo_opacity, v, vec4(0.0));
        imageStore(u_normal, v, vec4(0.0));
        imageStore(u_emission, v, vec4(0.0));
        return;
    }
    float n = float(count);
    vec3 albedo = vec3(u_accum[i], u_accum[i + 1u], u_accum[i + 2u]) / (255.0 * n);
    vec3 normal = vec3(int(u_accum[i + 4u]), int(u_accum[i + 5u]), int(u_accum[i + 6u])) / (127.0 * n);
    vec3 emission = vec3(u_accum[i + 7u], u_accum[i + 8u], u_accum[i + 9u]) / (LC_EMISSION_SCALE * n);
    imageStore(u_albedo_opacity, v, vec4(albedo, 1.0));
    // w: length of the mean normal; near 0 where opposite faces share a voxel.
    float len = length(normal);
    vec3 axis = normal;
    if (lc_two_sided(len)) {
        vec3 folded = vec3(int(u_accum[i + 10u]), int(u_accum[i + 11u]), int(u_accum[i + 12u]));
        if (length(folded) > 1e-4) axis = folded;
    }
    float axis_len = length(axis);
    imageStore(u_normal, v, vec4(axis_len > 1e-4 ? axis / axis_len : vec3(0.0), len));
    imageStore(u_emission, v, vec4(emission, 0.0));
}
