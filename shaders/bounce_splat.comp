// Multiple bounces: each listed texel sends its diffuse colour (base colour x
// (1 - metallic)) x (irradiance / pi), its diffusely reflected indirect
// radiance, to the voxel it lies in, on the side of that voxel's surface its
// normal faces (front = along the voxel's side axis, see voxel_resolve.comp),
// so the two faces of a thin wall keep their own bounced light. Integer sums
// (fixed point, u_scale units per radiance unit) keep it deterministic.
// Buried texels (under a block, behind a wall) send nothing: dilation
// overwrites them later, so the bake and the server's bounce feedback, which
// splats a dilated lightmap, splat the same values.
//
// The last bounce can send the whole rest of the series instead (gi/bounce.h):
// L + (L - L_previous) * u_tail_scale, the lightmap with the geometric tail of
// its increments. Three passes: the largest value (fixed-point scale), the sum
// of the reflected luminance (for the ratio of increments), the splat.
layout(local_size_x = 64) in;

#define LC_TEXEL_LIST_ACCESS readonly
#include "gi/texel_list.glsl"
#include "common/color.glsl"
#include "common/brdf.glsl"   // lc_diffuse_color
layout(std430, binding = 2) buffer BounceAccum {
    uint u_bounce_accum[];   // 8 per voxel: front r, g, b, texel count, back r, g, b, texel count
};
layout(std430, binding = 3) buffer BounceMax {
    uint u_max_bits;         // floatBitsToUint of the largest component (order-preserving for >= 0)
    uint u_luminance_sum;    // reflected luminance, fixed point (u_scale units)
};

layout(binding = 5) uniform sampler2D u_tsg_position;
layout(binding = 6) uniform sampler2D u_tsg_normal;
layout(binding = 7) uniform sampler2D u_tsg_albedo;     // base colour
layout(binding = 8) uniform sampler2D u_tsg_material;   // g = metallic
layout(binding = 3) uniform sampler2D u_lightmap;
layout(binding = 9) uniform sampler2D u_previous_lightmap;   // the lightmap of the previous bounce
layout(binding = 11) uniform sampler3D u_voxel_side_axis;
layout(binding = 4) uniform sampler2D u_buried;   // the cone tracer's mask: 1 = the point is inside geometry

uniform vec3 u_grid_origin;
uniform float u_voxel_size;
uniform int u_voxel_resolution;
const int LC_PASS_MAX = 0, LC_PASS_SUM = 1, LC_PASS_SPLAT = 2;
uniform int u_pass;
uniform float u_scale;
uniform float u_tail_scale;   // 0: the lightmap as it is

void main() {
    uint index = gl_GlobalInvocationID.x;
    if (index >= u_count) return;
    ivec2 t = lc_texel_of(u_texels[index]);
    // A buried texel's cones started inside geometry: no light of its own to send.
    if (texelFetch(u_buried, t, 0).r > 0.5) return;
    vec3 irradiance = texelFetch(u_lightmap, t, 0).rgb;
    if (u_tail_scale > 0.0) irradiance += (irradiance - texelFetch(u_previous_lightmap, t, 0).rgb) * u_tail_scale;
    // A metal reflects nothing diffusely (its base colour is its specular F0).
    vec3 albedo = lc_diffuse_color(texelFetch(u_tsg_albedo, t, 0).rgb, texelFetch(u_tsg_material, t, 0).g);
    vec3 value = albedo * max(irradiance, vec3(0.0));
    if (any(isnan(value)) || any(isinf(value))) value = vec3(0.0);
    if (u_pass == LC_PASS_MAX) {
        atomicMax(u_max_bits, floatBitsToUint(max(value.r, max(value.g, value.b))));
        return;
    }
    if (u_pass == LC_PASS_SUM) {
        atomicAdd(u_luminance_sum, uint(lc_luminance(value) * u_scale + 0.5));
        return;
    }
    ivec3 v = ivec3(floor((texelFetch(u_tsg_position, t, 0).xyz - u_grid_origin) / u_voxel_size));
    if (any(lessThan(v, ivec3(0))) || any(greaterThanEqual(v, ivec3(u_voxel_resolution)))) return;
    vec3 axis = texelFetch(u_voxel_side_axis, v, 0).xyz;
    bool back = dot(texelFetch(u_tsg_normal, t, 0).xyz, axis) < 0.0;
    uint i = uint(v.x + u_voxel_resolution * (v.y + u_voxel_resolution * v.z)) * 8u + (back ? 4u : 0u);
    uvec3 fixed_point = uvec3(value * u_scale + 0.5);
    atomicAdd(u_bounce_accum[i + 0u], fixed_point.r);
    atomicAdd(u_bounce_accum[i + 1u], fixed_point.g);
    atomicAdd(u_bounce_accum[i + 2u], fixed_point.b);
    atomicAdd(u_bounce_accum[i + 3u], 1u);
}
