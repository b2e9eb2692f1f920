// The BRDF every lightcast renderer uses (native and web must agree):
// Lambert diffuse plus GGX microfacet specular with the height-correlated
// Smith visibility term and Schlick's Fresnel (the glTF 2.0 metallic-roughness
// model). Roughness is perceptual; alpha = roughness^2.
#ifndef LC_BRDF_GLSL
#define LC_BRDF_GLSL

const float LC_PI = 3.14159265358979;

// Dielectrics reflect 4 % at normal incidence; metals tint by base colour.
vec3 lc_specular_f0(vec3 base_color, float metallic) {
    return mix(vec3(0.04), base_color, metallic);
}

// The specular cone's aperture (tangent of its half-angle) for a roughness:
// alpha, kept from collapsing to a ray or opening past 45 degrees. The
// per-pixel cone, the texture-space one and the directional lightmap's
// evaluation use the same cap (C++ twin: specular_cap_tan in
// gi/reference_tracer.h).
float lc_specular_cap_tan(float roughness) {
    return clamp(roughness * roughness, 0.05, 1.0);
}

vec3 lc_diffuse_color(vec3 base_color, float metallic) {
    return base_color * (1.0 - metallic);
}

vec3 lc_fresnel_schlick(vec3 f0, float cos_theta) {
    float f = pow(1.0 - clamp(cos_theta, 0.0, 1.0), 5.0);
    return f0 + (vec3(1.0) - f0) * f;
}

float lc_ggx_distribution(float n_dot_h, float alpha) {
    float a2 = alpha * alpha;
    float d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    return a2 / (LC_PI * d * d);
}

float lc_smith_visibility(float n_dot_v, float n_dot_l, float alpha) {
    float a2 = alpha * alpha;
    float gv = n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);
    float gl = n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);
    return 0.5 / max(gv + gl, 1e-6);
}

// BRDF times cos(theta_l): multiply by the light's incident radiance
// (irradiance at normal incidence for punctual lights) to get outgoing radiance.
vec3 lc_brdf_cos(vec3 base_color, float metallic, float roughness, vec3 n, vec3 v, vec3 l) {
    float n_dot_l = dot(n, l);
    if (n_dot_l <= 0.0) return vec3(0.0);
    float n_dot_v = max(dot(n, v), 1e-4);
    vec3 h = normalize(v + l);
    float n_dot_h = max(dot(n, h), 0.0);
    float v_dot_h = max(dot(v, h), 0.0);
    float alpha = max(roughness * roughness, 2e-3);  // keeps the GGX peak finite
    vec3 f = lc_fresnel_schlick(lc_specular_f0(base_color, metallic), v_dot_h);
    vec3 specular = f * lc_ggx_distribution(n_dot_h, alpha) * lc_smith_visibility(n_dot_v, n_dot_l, alpha);
    vec3 diffuse = (vec3(1.0) - f) * lc_diffuse_color(base_color, metallic) / LC_PI;
    return (diffuse + specular) * n_dot_l;
}

#endif
