// The codec's frame layout on the GPU (streaming/lightmap_codec.h,
// pack_lightmap; docs/codec.md): an N x N lightmap becomes a 2N x N RGBA8
// frame, curve(RGB) on the left and curve(A) as grey, or the directional
// gradient's codes, on the right. Codes come from the same 255 midpoints
// between decoded codes as on the CPU, so the frame is byte-identical and a
// server frame reads back 4 bytes per pixel instead of floats.
#include "common/brdf.glsl"
#include "common/indirect.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 0) uniform sampler2D u_rgb;        // RGB of the left half
layout(binding = 1) uniform sampler2D u_alpha;      // A (view layout)
layout(binding = 2) uniform sampler2D u_direction;  // xyz = u (directional_l1)
layout(rgba8, binding = 0) uniform writeonly image2D u_frame;

uniform int u_size;          // N
uniform int u_directional;   // 1: directional_l1, 0: rgb_left_alpha_right
uniform float u_midpoints[255];   // curve.decode((c + 0.5) / 255), increasing

uniform float u_log_scale;        // 255 / ln(1 + exposure * white)
uniform float u_exposure;

// round(255 * curve(x)) as the number of midpoints <= x (std::upper_bound):
// the curve's own value gives the code to within one, and the midpoints
// around it settle it exactly (two lookups instead of a binary search).
float tone_code(float x) {
    if (isnan(x) || !(x > 0.0)) return 0.0;
    int c = int(clamp(floor(log(1.0 + u_exposure * min(x, 3.0e38)) * u_log_scale + 0.5), 0.0, 255.0));
    while (c < 255 && u_midpoints[c] <= x) ++c;
    while (c > 0 && u_midpoints[c - 1] > x) --c;
    return float(c);
}

// direction_code: 128 + round(127 u / range), half away from zero, in 1..255.
float direction_code(float u) {
    if (isnan(u)) return 128.0;
    float s = u / LC_DIRECTION_RANGE * 127.0;
    float r = sign(s) * floor(abs(s) + 0.5);
    return clamp(128.0 + r, 1.0, 255.0);
}

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(t, ivec2(u_size)))) return;
    vec4 texel = texelFetch(u_rgb, t, 0);
    vec3 left = vec3(tone_code(texel.r), tone_code(texel.g), tone_code(texel.b));
    vec3 right;
    if (u_directional != 0) {
        vec3 u = texelFetch(u_direction, t, 0).xyz;
        right = vec3(direction_code(u.x), direction_code(u.y), direction_code(u.z));
    } else {
        right = vec3(tone_code(texelFetch(u_alpha, t, 0).a));
    }
    // Exact: k / 255 stored in UNORM8 is k again.
    imageStore(u_frame, t, vec4(left / 255.0, 1.0));
    imageStore(u_frame, t + ivec2(u_size, 0), vec4(right / 255.0, 1.0));
}
