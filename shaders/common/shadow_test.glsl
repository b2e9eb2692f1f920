// The shadow-map test every lightcast renderer uses (native and web agree).
// The includer declares its shadow samplers first and defines
//   float lc_shadow_2d(vec3 uv_layer, float ref)   // one hardware 2x2 comparison
//   vec2 lc_shadow_2d_texel()                      // 1 / shadow map size
//   float lc_shadow_cube(vec3 d, float layer, float ref)
// (GLSL 4.50 has cube map arrays; GLSL ES 3.00 has neither those nor
// non-constant sampler indexing, so each side looks up its own way.)
#ifndef LC_SHADOW_TEST_GLSL
#define LC_SHADOW_TEST_GLSL

// Fraction of the light that reaches `world` (1 = unshadowed). Normal offset
// by about one shadow texel avoids acne without a large constant bias.
float lc_shadow(LcLight light, LcLightSample s, vec3 world, vec3 n) {
    float layer = light.spot_shadow.z;
    if (layer < 0.0) return 1.0;
    int type = int(light.position_type.w + 0.5);
    float texel = light.shadow_texel.x * (type == LC_LIGHT_DIRECTIONAL ? 1.0 : s.distance);
    float n_dot_l = clamp(dot(n, s.l), 0.0, 1.0);
    vec3 p = world + n * texel * (1.5 + 2.0 * sqrt(1.0 - n_dot_l * n_dot_l));
    if (type == LC_LIGHT_POINT) {
        vec3 d = p - light.position_type.xyz;
        float ref = length(d) / light.spot_shadow.w - 0.5 * texel / light.spot_shadow.w;
        return lc_shadow_cube(d, layer, ref);
    }
    vec4 clip = light.shadow_matrix * vec4(p, 1.0);
    if (clip.w <= 0.0) return 0.0;
    vec3 ndc = clip.xyz / clip.w * 0.5 + 0.5;
    if (any(lessThan(ndc.xy, vec2(0.0))) || any(greaterThan(ndc.xy, vec2(1.0)))) return type == LC_LIGHT_SPOT ? 0.0 : 1.0;
    if (ndc.z >= 1.0) return 1.0;
    vec2 step_uv = lc_shadow_2d_texel();
    float lit = 0.0;
    for (int y = -1; y <= 1; ++y)   // 3x3 PCF of hardware 2x2 comparisons
        for (int x = -1; x <= 1; ++x)
            lit += lc_shadow_2d(vec3(ndc.xy + vec2(x, y) * step_uv, layer), ndc.z);
    return lit / 9.0;
}

#endif
