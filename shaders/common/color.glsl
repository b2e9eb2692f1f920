// Colour shared by native previews, the GI passes and the web page: BT.709
// luminance (as the codec measures it), and the display encoding (exposure in
// EV stops, clamp, sRGB transfer function).
#ifndef LC_COLOR_GLSL
#define LC_COLOR_GLSL

float lc_luminance(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }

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
