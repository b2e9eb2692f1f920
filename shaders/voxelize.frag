// Voxelization, fragment stage: add this surface's albedo, normal and
// emission to every voxel of the column it touches (conservative in depth:
// the triangle's depth over the whole voxel footprint).
#include "gi/voxel_accum.glsl"
#include "common/brdf.glsl"   // lc_diffuse_color

in vec3 f_voxel;
in vec2 f_uv0;
flat in vec3 f_normal;
flat in int f_axis;
flat in vec4 f_bounds;
flat in vec2 f_depth_range;

uniform vec4 u_base_color;
uniform float u_metallic;
uniform vec3 u_emission;
uniform int u_alpha_mask;
uniform float u_alpha_cutoff;
layout(binding = 0) uniform sampler2D u_base_color_tex;

ivec3 unproject(ivec2 xy, int z, int axis) {
    return axis == 0 ? ivec3(z, xy.x, xy.y) : (axis == 1 ? ivec3(xy.y, z, xy.x) : ivec3(xy.x, xy.y, z));
}

void main() {
    vec2 centre = gl_FragCoord.xy;
    if (any(lessThan(centre, f_bounds.xy)) || any(greaterThan(centre, f_bounds.zw))) discard;
    vec4 base = u_base_color * texture(u_base_color_tex, f_uv0);
    if (u_alpha_mask == 1 && base.a < u_alpha_cutoff) discard;

    float depth = f_voxel[f_axis];
    float half_range = 0.5 * (abs(dFdx(depth)) + abs(dFdy(depth)));
    float lo = max(depth - half_range, f_depth_range.x);
    float hi = min(depth + half_range, f_depth_range.y);
    int z0 = int(floor(lo)), z1 = int(floor(hi));
    if (z1 < z0) z1 = z0;
    ivec2 xy = ivec2(floor(centre));
    // What the surface reflects diffusely: a metal's colour is its specular
    // F0, not albedo (as the client's diffuse part and the reference's).
    uvec3 albedo = uvec3(clamp(lc_diffuse_color(base.rgb, u_metallic), 0.0, 1.0) * 255.0 + 0.5);
    ivec3 normal = ivec3(round(f_normal * 127.0));
    vec3 a = abs(f_normal);
    float largest = a.x >= a.y && a.x >= a.z ? f_normal.x : (a.y >= a.z ? f_normal.y : f_normal.z);
    ivec3 folded = largest < 0.0 ? -normal : normal;
    uvec3 emission = uvec3(min(u_emission, vec3(65535.0)) * LC_EMISSION_SCALE + 0.5);
    for (int z = z0; z <= z1 && z < z0 + 4; ++z) {
        ivec3 v = unproject(xy, z, f_axis);
        if (any(lessThan(v, ivec3(0))) || any(greaterThanEqual(v, ivec3(u_voxel_resolution)))) continue;
        uint base_index = lc_voxel_index(v) * LC_ACCUM_STRIDE;
        atomicAdd(u_accum[base_index + 0u], albedo.r);
        atomicAdd(u_accum[base_index + 1u], albedo.g);
        atomicAdd(u_accum[base_index + 2u], albedo.b);
        atomicAdd(u_accum[base_index + 3u], 1u);
        atomicAdd(u_accum[base_index + 4u], uint(normal.x));
        atomicAdd(u_accum[base_index + 5u], uint(normal.y));
        atomicAdd(u_accum[base_index + 6u], uint(normal.z));
        atomicAdd(u_accum[base_index + 7u], emission.r);
        atomicAdd(u_accum[base_index + 8u], emission.g);
        atomicAdd(u_accum[base_index + 9u], emission.b);
        atomicAdd(u_accum[base_index + 10u], uint(folded.x));
        atomicAdd(u_accum[base_index + 11u], uint(folded.y));
        atomicAdd(u_accum[base_index + 12u], uint(folded.z));
    }
}
