// Display encoding shared by native previews and the web page: exposure in
// EV stops, clamp, sRGB transfer function.
#ifndef LC_COLOR_GLSL
#define LC_COLOR_GLSL

vec3 lc_linear_to_srgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    vec3 lo = 12.92 * c;
    vec3 hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
    return mix(lo, hi, step(vec3(0.0031308), c));
}

vec3 lc_display(vec3 linear, float exposure_ev) {
    return lc_linear_to_srgb(linear * exp2(exposure_ev));
}

#endif
