// Reading a streamed lightmap frame (docs/protocol.md section 5): the decoded
// picture is 2N x N: RGB on the left half, A as grey on the right, every
// channel mapped by the log1p tone curve (docs/codec.md). The directional_l1
// layout is 2N x 2N: the same on top, the gradient u of directional specular
// below the RGB (code 128 + 127 u / LC_DIRECTION_RANGE). Shared so every
// client inverts the curve the same way. Needs common/indirect.glsl.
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

// The directional_l1 layout: RGB and A (the mean incident luminance) as
// above from the top half, the gradient u into `u`. v is clamped half a
// texel inside the top and bottom halves too.
vec4 lc_sample_stream_directional(sampler2D frame, vec2 uv, float lightmap_size, float exposure, float white, out vec3 u) {
    float lo = 0.5 / (2.0 * lightmap_size), hi = 0.5 - lo;
    vec2 t = clamp(uv * 0.5, vec2(lo), vec2(hi));
    vec3 rgb = lc_untone_log1p(texture(frame, t).rgb, exposure, white);
    float a = lc_untone_log1p(texture(frame, t + vec2(0.5, 0.0)).ggg, exposure, white).g;
    vec3 code = texture(frame, t + vec2(0.0, 0.5)).rgb * 255.0;
    u = (code - 128.0) * (LC_DIRECTION_RANGE / 127.0);
    return vec4(rgb, a);
}

#endif
