// Conservative rasterization in a geometry shader (GPU Gems 2, ch. 42):
// push every edge of a 2D triangle out by half a pixel diagonal so that each
// pixel the triangle touches gets a fragment. The fragment stage then clips
// to the triangle's bounding box grown by half a pixel, which removes the
// spikes that sharp corners produce.
#ifndef LC_CONSERVATIVE_GLSL
#define LC_CONSERVATIVE_GLSL

// p: the triangle in pixel units (counter-clockwise or not). Returns the
// expanded corners, in the same order.
void lc_expand_triangle(vec2 p[3], out vec2 q[3]) {
    float orientation = sign((p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y));
    if (orientation == 0.0) orientation = 1.0;
    vec3 lines[3];
    for (int i = 0; i < 3; ++i) {
        vec2 a = p[i], b = p[(i + 1) % 3];
        vec2 n = orientation * vec2(b.y - a.y, a.x - b.x);   // outward normal (unnormalised)
        float c = -dot(n, a);
        // Move the line out by the half pixel's extent along n.
        c -= 0.5 * (abs(n.x) + abs(n.y));
        lines[i] = vec3(n, c);
    }
    for (int i = 0; i < 3; ++i) {
        // Corner i lies on lines i-1 and i.
        vec3 l0 = lines[(i + 2) % 3], l1 = lines[i];
        vec3 x = cross(l0, l1);
        q[i] = abs(x.z) > 1e-12 ? x.xy / x.z : p[i];
    }
}

#endif
