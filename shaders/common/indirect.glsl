// How a renderer adds the lightmap's indirect light (native and web agree).
// Lightmap RGB is the diffuse indirect irradiance divided by pi, so a
// Lambertian surface's indirect radiance is diffuse colour * RGB. A is the
// luminance arriving along the reflected view direction (one specular cone);
// it is scaled by the Fresnel term at the view angle.
#ifndef LC_INDIRECT_GLSL
#define LC_INDIRECT_GLSL

vec3 lc_indirect(vec3 base_color, float metallic, vec3 n, vec3 v, vec4 lightmap) {
    vec3 diffuse = lc_diffuse_color(base_color, metallic) * lightmap.rgb;
    vec3 fresnel = lc_fresnel_schlick(lc_specular_f0(base_color, metallic), max(dot(n, v), 0.0));
    return diffuse + fresnel * lightmap.a;
}

#endif
