// The page's shadow-map lookups (GLSL ES 3.00): a 2D array for directional and
// spot lights; WebGL2 has no cube map arrays and indexes sampler arrays only
// with constants, so point lights use up to two separate cubes. The test
// itself is common/shadow_test.glsl, shared with the native renderer.
uniform highp sampler2DArrayShadow u_shadow_2d;
uniform highp samplerCubeShadow u_shadow_cube0;
uniform highp samplerCubeShadow u_shadow_cube1;

float lc_shadow_2d(vec3 uv_layer, float ref) { return texture(u_shadow_2d, vec4(uv_layer, ref)); }
vec2 lc_shadow_2d_texel() { return 1.0 / vec2(textureSize(u_shadow_2d, 0).xy); }
float lc_shadow_cube(vec3 d, float layer, float ref) {
    if (layer < 0.5) return texture(u_shadow_cube0, vec4(d, ref));
    return texture(u_shadow_cube1, vec4(d, ref));
}

#include "common/shadow_test.glsl"
