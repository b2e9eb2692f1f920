// How a renderer adds the lightmap's indirect light (native and web agree).
// Lightmap RGB is the diffuse indirect irradiance divided by pi, so a
// Lambertian surface's indirect radiance is diffuse colour * RGB. The
// specular part is a luminance scaled by the Fresnel term at the view angle:
//   view mode: A is the luminance arriving along the reflected view
//     direction of the server's chosen eye (one specular cone);
//   directional mode: the incident luminance over the texel's hemisphere is
//     Y(w) ~ Y (1 + u.(w - 2n/3)), with Y the luminance of RGB (the cosine-
//     weighted mean, whose mean direction is 2n/3) and u its gradient (world
//     space); every client evaluates it for its own eye
//     (lc_specular_directional). A is not used (the stream does not carry it).
#ifndef LC_INDIRECT_GLSL
#define LC_INDIRECT_GLSL

// |u| per component is clamped to this on the server; the stream maps
// [-range, range] to [0, 1] (docs/codec.md, layout directional_l1).
#define LC_DIRECTION_RANGE 4.0

#include "common/brdf.glsl"    // lc_diffuse_color, lc_fresnel_schlick, lc_specular_f0, lc_specular_cap_tan
#include "common/color.glsl"   // lc_luminance

// What the specular luminance is scaled by.
vec3 lc_indirect_fresnel(vec3 base_color, float metallic, vec3 n, vec3 v) {
    return lc_fresnel_schlick(lc_specular_f0(base_color, metallic), max(dot(n, v), 0.0));
}

vec3 lc_indirect(vec3 base_color, float metallic, vec3 n, vec3 v, vec4 lightmap) {
    vec3 diffuse = lc_diffuse_color(base_color, metallic) * lightmap.rgb;
    return diffuse + lc_indirect_fresnel(base_color, metallic, n, v) * lightmap.a;
}

// The luminance a specular cone along reflect(-v, n) gathers, from the
// directional lightmap (mean y, gradient u): the linear model's mean over the
// cone's cap, whose mean direction is r (1 + cos theta) / 2, with the same
// aperture as the per-pixel cone (gi/cone_trace.glsl lc_trace_specular).
float lc_specular_directional(float y, vec3 u, vec3 n, vec3 v, float roughness) {
    vec3 r = reflect(-v, n);
    float tan_half = lc_specular_cap_tan(roughness);
    float cap_mean = 0.5 * (1.0 + inversesqrt(1.0 + tan_half * tan_half));
    return y * max(1.0 + dot(u, cap_mean * r - (2.0 / 3.0) * n), 0.0);
}

// `rgb`: the lightmap's diffuse RGB, whose luminance anchors the model.
vec3 lc_indirect_directional(vec3 base_color, float metallic, float roughness, vec3 n, vec3 v, vec3 rgb, vec3 u) {
    return lc_indirect(base_color, metallic, n, v,
                       vec4(rgb, lc_specular_directional(lc_luminance(rgb), u, n, v, roughness)));
}

#endif
