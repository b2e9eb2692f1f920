// Reading a streamed lightmap frame (docs/protocol.md section 5): the decoded
// picture is 2N x N: RGB on the left half, A as grey on the right, every
// channel mapped by the log1p tone curve (docs/codec.md). The directional_l1
// layout is 2N x N too: RGB on the left, the gradient u of directional
// specular on the right (code 128 + 127 u / LC_DIRECTION_RANGE), no A. Shared
// so every client inverts the curve the same way. Needs common/indirect.glsl.
#ifndef LC_LIGHTMAP_STREAM_GLSL
#define LC_LIGHTMAP_STREAM_GLSL

// Inverse of e = ln(1 + k L) / ln(1 + k W): exposure k, white W.
vec3 lc_untone_log1p(vec3 e, float exposure, float white) {
    return (exp(e * log(1.0 + exposure * white)) - 1.0) / exposure;
}

// RGB and A of the lightmap at TEXCOORD_1 `uv` from the packed frame
// `frame` (N = lightmap_size). u is clamped half a texel inside each half so
// bilinear filtering never mixes them.
vec4 lc_sample_stream(sampler2D frame, vec2 uv, float lightmap_size, float exposure, float white) {
    float lo = 0.5 / (2.0 * lightmap_size), hi = 0.5 - lo;
    float u = clamp(uv.x * 0.5, lo, hi);
    vec3 rgb = lc_untone_log1p(texture(frame, vec2(u, uv.y)).rgb, exposure, white);
    // G: the grey half's luma-heaviest channel, least touched by chroma error.
    float a = lc_untone_log1p(texture(frame, vec2(u + 0.5, uv.y)).ggg, exposure, white).g;
    return vec4(rgb, a);
}

// The directional_l1 layout: RGB as above, A = its luminance (what anchors
// the directional model, common/indirect.glsl), the gradient u from the
// right half into `u`.
vec4 lc_sample_stream_directional(sampler2D frame, vec2 uv, float lightmap_size, float exposure, float white, out vec3 u) {
    float lo = 0.5 / (2.0 * lightmap_size), hi = 0.5 - lo;
    float x = clamp(uv.x * 0.5, lo, hi);
    vec3 rgb = lc_untone_log1p(texture(frame, vec2(x, uv.y)).rgb, exposure, white);
    vec3 code = texture(frame, vec2(x + 0.5, uv.y)).rgb * 255.0;
    u = (code - 128.0) * (LC_DIRECTION_RANGE / 127.0);
    return vec4(rgb, lc_luminance(rgb));
}

#endif
