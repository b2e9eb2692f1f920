// Light injection: the radiance each voxel's surface sends out, per side of
// its surface (front = along the voxel's side axis, back = against it), i.e. its
// albedo times the direct light of every punctual light (shadowed through the
// lights' shadow maps: the light-view maps) and of every area light (emissive
// surfaces, gi/area_light.glsl; their own emission is not in u_voxel_emission
// then), plus its emission, plus the light of earlier bounces (u_bounce).
// Written premultiplied by opacity.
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
#include "gi/area_light.glsl"
#include "gi/voxel_sides.glsl"

layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

layout(binding = 10) uniform sampler3D u_albedo_opacity;
layout(binding = 11) uniform sampler3D u_voxel_normal;
layout(binding = 12) uniform sampler3D u_voxel_emission;
layout(binding = 13) uniform sampler3D u_bounce;   // gi/bounce.h: front sides, then back sides along z
layout(rgba16f, binding = 0) uniform writeonly image3D u_radiance;        // the front side (+axis)
layout(rgba16f, binding = 1) uniform writeonly image3D u_radiance_back;   // the back side (-axis)

uniform vec3 u_grid_origin;
uniform float u_voxel_size;
uniform int u_voxel_resolution;
uniform int u_direct;   // 0: leave direct light out (bounce-only tests)
uniform int u_has_bounce;

// Irradiance on the side of the voxel's surface that faces `side`. The voxel
// centre can lie up to half a diagonal behind that surface: shadows are looked
// up from a point on that side.
vec3 side_irradiance(vec3 p, vec3 side) {
    vec3 irradiance = vec3(0.0);
    vec3 q = p + side * (0.87 * u_voxel_size);
    for (int i = 0; i < u_light_count.x; ++i) {
        LcLightSample s = lc_sample_light(u_lights[i], p);
        float cos_theta = max(dot(side, s.l), 0.0);
        if (cos_theta <= 0.0) continue;
        irradiance += s.radiance * cos_theta * lc_shadow(u_lights[i], s, q, side);
    }
    // A later bounce binds an empty set: u_bounce, splatted from the lightmap,
    // already holds what the area lights' light reflects.
    for (int i = 0; i < lc_area_light_count(); ++i) {
        vec3 e = lc_area_light_unoccluded(i, q, side);
        if (any(greaterThan(e, vec3(0.0)))) irradiance += e * lc_area_light_visibility(i, q, side);
    }
    return irradiance;
}

void main() {
    ivec3 v = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(v, ivec3(u_voxel_resolution)))) return;
    vec4 albedo = texelFetch(u_albedo_opacity, v, 0);
    if (albedo.a <= 0.0) {
        imageStore(u_radiance, v, vec4(0.0));
        imageStore(u_radiance_back, v, vec4(0.0));
        return;
    }
    // xyz: the side axis (the mean normal, or a thin wall's axis where its
    // faces cancel the mean, see voxel_resolve.comp); w < 0.3: two-sided.
    vec4 nrm = texelFetch(u_voxel_normal, v, 0);
    bool two_sided = lc_two_sided(nrm.w);
    vec3 p = u_grid_origin + (vec3(v) + 0.5) * u_voxel_size;
    vec3 front = vec3(0.0), back = vec3(0.0);
    if (u_direct == 1) {
        front = side_irradiance(p, nrm.xyz);
        // The back of a one-sided surface is lit only by light from behind
        // it (an open sheet); inside a closed solid its shadow lookup fails,
        // and a thin solid's far face lies within the lookup's offset: the
        // near face of a 14 cm shell found the sunlit outside there.
        bool inside = !two_sided && lc_solid_behind(u_voxel_normal, v, nrm.xyz);
        back = inside ? vec3(0.0) : side_irradiance(p, -nrm.xyz);
    }
    vec3 emission = texelFetch(u_voxel_emission, v, 0).rgb;
    vec3 bounce = vec3(0.0), bounce_back = vec3(0.0);
    if (u_has_bounce == 1) {
        bounce = texelFetch(u_bounce, v, 0).rgb;
        bounce_back = texelFetch(u_bounce, v + ivec3(0, 0, u_voxel_resolution), 0).rgb;
    }
    vec3 radiance = albedo.rgb / LC_PI * front + emission + bounce;
    vec3 radiance_back = albedo.rgb / LC_PI * back + (two_sided ? emission : vec3(0.0)) + bounce_back;
    // RGBA16F ends at 65504: clamp so extreme lights saturate instead of turning Inf.
    imageStore(u_radiance, v, vec4(min(radiance, vec3(LC_HALF_MAX)), 1.0));
    imageStore(u_radiance_back, v, vec4(min(radiance_back, vec3(LC_HALF_MAX)), 1.0));
}
