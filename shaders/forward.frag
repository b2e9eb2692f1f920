// Forward shading of direct light: every punctual light with its shadow map,
// the shared BRDF, plus emission. Output is linear HDR radiance.
#include "common/brdf.glsl"
#include "common/punctual_light.glsl"

#ifndef LC_MAX_LIGHTS
#define LC_MAX_LIGHTS 16
#endif

layout(std140, binding = 0) uniform LightBlock {
    ivec4 u_light_count;   // x = number of lights
    LcLight u_lights[LC_MAX_LIGHTS];
};

#include "shadow_lookup.glsl"

in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv0;
in vec2 v_uv1;

uniform vec3 u_camera_position;
uniform vec4 u_base_color;
uniform float u_metallic;
uniform float u_roughness;
uniform vec3 u_emission;
uniform int u_alpha_mask;
uniform float u_alpha_cutoff;
layout(binding = 0) uniform sampler2D u_base_color_tex;

layout(location = 0) out vec4 o_color;

void main() {
    vec4 base = u_base_color * texture(u_base_color_tex, v_uv0);
    if (u_alpha_mask == 1 && base.a < u_alpha_cutoff) discard;
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;   // thin and double-sided geometry shades its visible side
    vec3 v = normalize(u_camera_position - v_world);

    vec3 color = u_emission;
    for (int i = 0; i < u_light_count.x; ++i) {
        LcLightSample s = lc_sample_light(u_lights[i], v_world);
        vec3 f = lc_brdf_cos(base.rgb, u_metallic, u_roughness, n, v, s.l);
        if (all(equal(f, vec3(0.0))) || all(equal(s.radiance, vec3(0.0)))) continue;
        color += f * s.radiance * lc_shadow(u_lights[i], s, v_world, n);
    }
    o_color = vec4(color, 1.0);
}
