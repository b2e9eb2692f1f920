// One dilation step: every texel without a value takes the mean of its
// neighbours that have one (8-neighbourhood), so bilinear sampling at chart
// edges never blends in empty padding.
layout(local_size_x = 8, local_size_y = 8) in;

layout(rgba16f, binding = 0) uniform readonly image2D u_src;
layout(r8, binding = 1) uniform readonly image2D u_src_filled;
layout(rgba16f, binding = 2) uniform writeonly image2D u_dst;
layout(r8, binding = 3) uniform writeonly image2D u_dst_filled;

uniform int u_resolution;

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(t, ivec2(u_resolution)))) return;
    if (imageLoad(u_src_filled, t).r > 0.5) {
        imageStore(u_dst, t, imageLoad(u_src, t));
        imageStore(u_dst_filled, t, vec4(1.0));
        return;
    }
    vec4 sum = vec4(0.0);
    float n = 0.0;
    for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x) {
            ivec2 q = t + ivec2(x, y);
            if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, ivec2(u_resolution)))) continue;
            if (imageLoad(u_src_filled, q).r > 0.5) {
                sum += imageLoad(u_src, q);
                n += 1.0;
            }
        }
    imageStore(u_dst, t, n > 0.0 ? sum / n : vec4(0.0));
    imageStore(u_dst_filled, t, vec4(n > 0.0 ? 1.0 : 0.0));
}
