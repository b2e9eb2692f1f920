// Forward shading: direct light from every punctual light with its shadow
// map and the shared BRDF, emission, and indirect light by LC_GI_MODE:
//   0 none, 1 the lightmap (TEXCOORD_1), 2 cone tracing per pixel (screen-vct)
//   plus the emissive surfaces' analytic light, as the lightmap holds it,
//   3 a directional lightmap: the lightmap plus its gradient texture, the
//   specular part evaluated for this eye (common/indirect.glsl),
//   4 the lightmap's diffuse part with the specular cone traced per pixel
//   (bench views: isolates the specular part's error).
// Output is linear HDR radiance, or one AOV (u_output).
#include "common/brdf.glsl"
#include "common/punctual_light.glsl"
#include "common/indirect.glsl"

#ifndef LC_MAX_LIGHTS
#define LC_MAX_LIGHTS 16
#endif
#ifndef LC_GI_MODE
#define LC_GI_MODE 0
#endif
#ifdef LC_EARLY_DEPTH_TEST
// After the renderer's depth pre-pass: hidden fragments never run (their
// cones are not traced); depth writes are off, so the discard below is safe.
layout(early_fragment_tests) in;
#endif

layout(std140, binding = 0) uniform LightBlock {
    ivec4 u_light_count;   // x = number of lights
    LcLight u_lights[LC_MAX_LIGHTS];
};

#include "shadow_lookup.glsl"

#if LC_GI_MODE == 1 || LC_GI_MODE == 3 || LC_GI_MODE == 4
layout(binding = 3) uniform sampler2D u_lightmap;
#endif
#if LC_GI_MODE == 3
layout(binding = 4) uniform sampler2D u_lightmap_direction;   // xyz = u
#elif LC_GI_MODE == 2 || LC_GI_MODE == 4
#include "gi/cone_trace.glsl"
#include "gi/area_light.glsl"
#endif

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
// 0 combined, 1 direct, 2 indirect, 3 albedo, 4 its specular part, 5 its
// diffuse part; the surface for per-pixel ground truth (bench views): 6 world
// position and roughness, 7 normal, 8 the specular part's Fresnel factor
uniform int u_output;
layout(binding = 0) uniform sampler2D u_base_color_tex;

layout(location = 0) out vec4 o_color;

void main() {
    vec4 base = u_base_color * texture(u_base_color_tex, v_uv0);
    if (u_alpha_mask == 1 && base.a < u_alpha_cutoff) discard;
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;   // thin and double-sided geometry shades its visible side
    vec3 v = normalize(u_camera_position - v_world);

    vec3 direct = u_emission;
    for (int i = 0; i < u_light_count.x; ++i) {
        LcLightSample s = lc_sample_light(u_lights[i], v_world);
        vec3 f = lc_brdf_cos(base.rgb, u_metallic, u_roughness, n, v, s.l);
        if (all(equal(f, vec3(0.0))) || all(equal(s.radiance, vec3(0.0)))) continue;
        direct += f * s.radiance * lc_shadow(u_lights[i], s, v_world, n);
    }

    vec4 gi = vec4(0.0);
#if LC_GI_MODE == 1 || LC_GI_MODE == 3
    gi = texture(u_lightmap, v_uv1);
#elif LC_GI_MODE == 4
    gi = vec4(texture(u_lightmap, v_uv1).rgb, lc_trace_specular(v_world, n, v, u_roughness));
#elif LC_GI_MODE == 2
    gi = lc_trace_texel_gi(v_world, n, v, u_roughness);
    gi.rgb += lc_area_irradiance(v_world, n) / LC_PI;   // what the lightmap adds per texel
#endif
#if LC_GI_MODE == 3
    vec3 indirect = lc_indirect_directional(base.rgb, u_metallic, u_roughness, n, v, gi.rgb,
                                            texture(u_lightmap_direction, v_uv1).xyz);
#else
    vec3 indirect = lc_indirect(base.rgb, u_metallic, n, v, gi);
#endif

    vec3 color = direct + indirect;
    if (u_output == 1) color = direct;
    else if (u_output == 2) color = indirect;
    else if (u_output == 3) color = base.rgb;
    else if (u_output == 4) color = indirect - lc_diffuse_color(base.rgb, u_metallic) * gi.rgb;
    else if (u_output == 5) color = lc_diffuse_color(base.rgb, u_metallic) * gi.rgb;
    else if (u_output == 7) color = n;
    else if (u_output == 8) color = lc_indirect_fresnel(base.rgb, u_metallic, n, v);
    else if (u_output == 9) color = gi.rgb;
    o_color = u_output == 6 ? vec4(v_world, u_roughness) : vec4(color, 1.0);
}
