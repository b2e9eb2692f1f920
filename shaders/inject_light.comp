// Light injection: the radiance each voxel's surface sends out, i.e. its
// albedo times the direct light of every punctual light (shadowed through the
// lights' shadow maps: the light-view maps), plus its emission, plus the light
// of earlier bounces (u_bounce). Written premultiplied by opacity.
#include "common/brdf.glsl"
#include "common/punctual_light.glsl"

const float LC_HALF_MAX = 65000.0;

#ifndef LC_MAX_LIGHTS
#define LC_MAX_LIGHTS 16
#endif

layout(std140, binding = 0) uniform LightBlock {
    ivec4 u_light_count;
    LcLight u_lights[LC_MAX_LIGHTS];
};

#include "shadow_lookup.glsl"

layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

layout(binding = 10) uniform sampler3D u_albedo_opacity;
layout(binding = 11) uniform sampler3D u_voxel_normal;
layout(binding = 12) uniform sampler3D u_voxel_emission;
layout(binding = 13) uniform sampler3D u_bounce;
layout(rgba16f, binding = 0) uniform writeonly image3D u_radiance;

uniform vec3 u_grid_origin;
uniform float u_voxel_size;
uniform int u_voxel_resolution;
uniform int u_direct;   // 0: leave direct light out (bounce-only tests)

void main() {
    ivec3 v = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(v, ivec3(u_voxel_resolution)))) return;
    vec4 albedo = texelFetch(u_albedo_opacity, v, 0);
    if (albedo.a <= 0.0) {
        imageStore(u_radiance, v, vec4(0.0));
        return;
    }
    vec4 nrm = texelFetch(u_voxel_normal, v, 0);
    // Opposite faces in one voxel (a thin wall) cancel the mean normal: then
    // the voxel is lit from either side.
    bool two_sided = nrm.w < 0.3;
    vec3 p = u_grid_origin + (vec3(v) + 0.5) * u_voxel_size;
    vec3 irradiance = vec3(0.0);
    for (int i = 0; i < u_light_count.x && u_direct == 1; ++i) {
        LcLightSample s = lc_sample_light(u_lights[i], p);
        float cos_theta = two_sided ? 1.0 : max(dot(nrm.xyz, s.l), 0.0);
        if (cos_theta <= 0.0) continue;
        // The voxel centre can lie up to half a diagonal behind its surface:
        // look the shadow up from the lit side.
        vec3 side = two_sided ? s.l : nrm.xyz;
        vec3 q = p + side * (0.87 * u_voxel_size);
        irradiance += s.radiance * cos_theta * lc_shadow(u_lights[i], s, q, side);
    }
    vec3 radiance = albedo.rgb / LC_PI * irradiance + texelFetch(u_voxel_emission, v, 0).rgb +
                    texelFetch(u_bounce, v, 0).rgb;
    // RGBA16F ends at 65504: clamp so extreme lights saturate instead of turning Inf.
    imageStore(u_radiance, v, vec4(min(radiance, vec3(LC_HALF_MAX)), 1.0));
}
