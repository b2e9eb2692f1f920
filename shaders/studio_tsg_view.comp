// Studio, TSG panel: one texture-space G-buffer channel as a display image.
// Position is normalised to the scene bounds, normals map [-1,1] to [0,1],
// albedo is sRGB-encoded, validity is 1 = white, 0.5 (edge texel) = amber.
#include "common/color.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 0) uniform sampler2D u_position;   // xyz world, w validity
layout(binding = 1) uniform sampler2D u_normal;
layout(binding = 2) uniform sampler2D u_albedo;
layout(binding = 3) uniform sampler2D u_material;   // r roughness, g metallic
layout(rgba8, binding = 0) uniform writeonly image2D u_out;

uniform int u_resolution;
uniform int u_mode;   // 0 position, 1 normal, 2 albedo, 3 material, 4 validity
uniform vec3 u_bounds_min;
uniform vec3 u_bounds_max;

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(t, ivec2(u_resolution)))) return;
    vec4 p = texelFetch(u_position, t, 0);
    vec3 c = vec3(0.0);
    if (u_mode == 4) {
        c = p.w >= 1.0 ? vec3(1.0) : p.w > 0.0 ? vec3(1.0, 0.7, 0.1) : vec3(0.0);
    } else if (p.w > 0.0) {
        if (u_mode == 0) c = clamp((p.xyz - u_bounds_min) / max(u_bounds_max - u_bounds_min, vec3(1e-6)), 0.0, 1.0);
        else if (u_mode == 1) c = texelFetch(u_normal, t, 0).xyz * 0.5 + 0.5;
        else if (u_mode == 2) c = lc_linear_to_srgb(texelFetch(u_albedo, t, 0).rgb);
        else c = vec3(texelFetch(u_material, t, 0).rg, 0.0);
    }
    imageStore(u_out, t, vec4(c, 1.0));
}
