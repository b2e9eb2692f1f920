// Mean bounced radiance per voxel from the splatted sums.
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

layout(std430, binding = 2) readonly buffer BounceAccum {
    uint u_bounce_accum[];
};
layout(rgba16f, binding = 0) uniform writeonly image3D u_bounce;

uniform int u_voxel_resolution;
uniform float u_scale;

void main() {
    ivec3 v = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(v, ivec3(u_voxel_resolution)))) return;
    uint i = uint(v.x + u_voxel_resolution * (v.y + u_voxel_resolution * v.z)) * 4u;
    uint n = u_bounce_accum[i + 3u];
    vec3 mean = n > 0u ? vec3(u_bounce_accum[i], u_bounce_accum[i + 1u], u_bounce_accum[i + 2u]) / (u_scale * float(n))
                       : vec3(0.0);
    imageStore(u_bounce, v, vec4(min(mean, vec3(65000.0)), 0.0));
}
