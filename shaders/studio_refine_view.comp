// Studio, Lightmap panel: the progressive refinement's state per texel as a
// heat map (gi/lightmap_refiner.h): u_mode 0 the paths traced (log2, blue
// few .. yellow many), 1 the relative standard error of the path-traced
// luminance (green at or below the target .. red at 10x it); grey: buried,
// black: no refined texel.
layout(local_size_x = 8, local_size_y = 8) in;

layout(std430, binding = 17) readonly buffer LcAccum { vec4 lc_sum[]; };
layout(std430, binding = 18) readonly buffer LcMoments { vec4 lc_moments[]; };
layout(r32i, binding = 1) uniform readonly iimage2D u_texel_map;
layout(rgba8, binding = 0) uniform writeonly image2D u_out;

uniform int u_resolution;
uniform int u_mode;
uniform float u_target;       // the target relative SE
uniform float u_floor;        // luminance floor of the relative SE
uniform float u_max_paths;    // paths that show as the top of the scale

vec3 ramp(float x) {   // 0 .. 1: blue, cyan, green, yellow, red
    x = clamp(x, 0.0, 1.0);
    return clamp(vec3(4.0 * x - 2.0, x < 0.5 ? 4.0 * x : 4.0 - 4.0 * x, 2.0 - 4.0 * x), 0.0, 1.0);
}

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(t, ivec2(u_resolution)))) return;
    int i = imageLoad(u_texel_map, t).r;
    vec3 c = vec3(0.0);
    if (i >= 0) {
        vec4 sum = lc_sum[i];
        vec4 mom = lc_moments[i];
        float n = sum.w;
        if (2.0 * mom.z > n + mom.w && n > 0.0) {
            c = vec3(0.35);
        } else if (u_mode == 0) {
            c = n > 0.0 ? ramp(log2(1.0 + n) / log2(1.0 + u_max_paths)) : vec3(0.1, 0.0, 0.2);
        } else {
            float mean = n > 0.0 ? mom.x / n : 0.0;
            float se = n > 1.0 ? sqrt(max(0.0, (mom.y - n * mean * mean) / (n - 1.0)) / n) : 1e30;
            float rel = se / max(mean, u_floor);
            c = ramp(0.5 + 0.5 * log(max(rel / u_target, 1e-6)) / log(10.0));
        }
    }
    imageStore(u_out, t, vec4(c, 1.0));
}
