// A refined texel's state from its path sums (gi/lightmap_refiner.h), shared
// by the list pass (which texels to trace) and the resolve pass (a converged
// texel publishes its path-traced mean alone).
#ifndef LC_REFINE_STATE_GLSL
#define LC_REFINE_STATE_GLSL

uniform float u_min_paths;
uniform float u_max_paths;
uniform float u_target_rel_se;
uniform float u_floor;          // luminance floor of the relative error

// sum: RGB sum + paths; mom: sum Y, sum Y^2, first hits on back faces, non-finite paths.
bool lc_refine_buried(vec4 sum, vec4 mom) { return 2.0 * mom.z > sum.w + mom.w; }

// The per-path variance of the luminance, at least the floor squared: a
// texel whose few paths all found nothing has a sample variance of 0, which
// is no evidence (on Sponza 2162 texels closed at 0 after 16 paths, the
// reference has 0.0017 there). Dark texels so take 1 / target^2 paths.
float lc_refine_variance(vec4 sum, vec4 mom) {
    float n = sum.w;
    float mean = mom.x / n;
    return max(max(0.0, (mom.y - n * mean * mean) / max(n - 1.0, 1.0)), u_floor * u_floor);
}

bool lc_refine_closed(vec4 sum, vec4 mom) {
    float n = sum.w;
    if (n < u_min_paths) return false;
    // Buried (inside geometry) is decided on 4x the minimum: a texel near
    // half its first hits on back faces flips between the two on few paths.
    if ((lc_refine_buried(sum, mom) && n >= 4.0 * u_min_paths) || n >= u_max_paths) return true;
    return sqrt(lc_refine_variance(sum, mom) / n) <= u_target_rel_se * max(mom.x / n, u_floor);
}

#endif
