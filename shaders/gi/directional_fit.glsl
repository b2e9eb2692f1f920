// Directional specular's gradient from path moments (gi/reference_tracer.h
// gradient_fit, its C++ twin): for cosine-distributed directions w around n,
// Cov(w) = diag(1/4, 1/4, 1/18) in the tangent frame, so the least-squares
// fit's gradient from a moment m = E[Y (w - 2n/3)] is Cov^-1 m =
// 4 (I - n n^T) m + 18 n n^T m.
#ifndef LC_DIRECTIONAL_FIT_GLSL
#define LC_DIRECTIONAL_FIT_GLSL

vec3 lc_gradient_fit(vec3 m, vec3 n) {
    float along = dot(m, n);
    return 4.0 * (m - along * n) + 18.0 * along * n;
}

#endif
