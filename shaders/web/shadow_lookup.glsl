// Shadow lookups in GLSL ES 3.00, the same test as shaders/shadow_lookup.glsl:
// WebGL2 has no cube map arrays and indexes sampler arrays only with
// constants, so point lights use up to LC_WEB_CUBE_SHADOWS separate cubes.
uniform highp sampler2DArrayShadow u_shadow_2d;
uniform highp samplerCubeShadow u_shadow_cube0;
uniform highp samplerCubeShadow u_shadow_cube1;
#define LC_WEB_CUBE_SHADOWS 2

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
        if (layer < 0.5) return texture(u_shadow_cube0, vec4(d, ref));
        return texture(u_shadow_cube1, vec4(d, ref));
    }
    vec4 clip = light.shadow_matrix * vec4(p, 1.0);
    if (clip.w <= 0.0) return 0.0;
    vec3 ndc = clip.xyz / clip.w * 0.5 + 0.5;
    if (any(lessThan(ndc.xy, vec2(0.0))) || any(greaterThan(ndc.xy, vec2(1.0)))) return type == LC_LIGHT_SPOT ? 0.0 : 1.0;
    if (ndc.z >= 1.0) return 1.0;
    vec2 step_uv = 1.0 / vec2(textureSize(u_shadow_2d, 0).xy);
    float lit = 0.0;
    for (int y = -1; y <= 1; ++y)   // 3x3 PCF of hardware 2x2 comparisons
        for (int x = -1; x <= 1; ++x)
            lit += texture(u_shadow_2d, vec4(ndc.xy + vec2(x, y) * step_uv, layer, ndc.z));
    return lit / 9.0;
}
