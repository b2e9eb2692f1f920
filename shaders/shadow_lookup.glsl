// Native shadow-map lookups (GLSL 4.50: one 2D array for directional and spot
// lights, one cube map array for point lights); the test itself is
// common/shadow_test.glsl, shared with the web page.
layout(binding = 1) uniform sampler2DArrayShadow u_shadow_2d;
layout(binding = 2) uniform samplerCubeArrayShadow u_shadow_cube;

float lc_shadow_2d(vec3 uv_layer, float ref) { return texture(u_shadow_2d, vec4(uv_layer, ref)); }
vec2 lc_shadow_2d_texel() { return 1.0 / vec2(textureSize(u_shadow_2d, 0).xy); }
float lc_shadow_cube(vec3 d, float layer, float ref) { return texture(u_shadow_cube, vec4(d, layer), ref); }

#include "common/shadow_test.glsl"
