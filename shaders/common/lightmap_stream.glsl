// Reading a streamed lightmap frame (docs/protocol.md section 5): the decoded
// picture is 2N x N: RGB on the left half, A as grey on the right, every
// channel mapped by the log1p tone curve (docs/codec.md). Shared so every client inverts the curve the same way.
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

#endif
