// Whether two texels of the atlas lie on the same surface, for the filters
// that pool neighbours (refine_pool.comp, direction_smooth.comp): the
// normals agree, and within the window the world distance matches the atlas
// distance and stays in the texel's plane (so neither another chart nor a
// fold of this one counts). Needs u_tsg_position (w = validity) and
// u_tsg_normal declared by the includer.
#ifndef LC_SAME_SURFACE_GLSL
#define LC_SAME_SURFACE_GLSL

// The world size of one texel at t: the nearest valid 4-neighbour on the
// same surface; 0 when there is none (an isolated texel pools nothing).
float lc_texel_world_size(ivec2 t, int resolution) {
    vec3 p = texelFetch(u_tsg_position, t, 0).xyz;
    vec3 nrm = texelFetch(u_tsg_normal, t, 0).xyz;
    float h = 1e30;
    for (int k = 0; k < 4; ++k) {
        ivec2 o = ivec2(k == 0 ? 1 : k == 1 ? -1 : 0, k == 2 ? 1 : k == 3 ? -1 : 0);
        ivec2 q = t + o;
        if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, ivec2(resolution)))) continue;
        vec4 pq = texelFetch(u_tsg_position, q, 0);
        if (pq.w > 0.0 && dot(texelFetch(u_tsg_normal, q, 0).xyz, nrm) > 0.95) h = min(h, length(pq.xyz - p));
    }
    return h >= 1e29 ? 0.0 : h;
}

// Texel t + offset on the surface of texel t, whose position and normal are
// p and nrm (world texel size h > 0).
bool lc_same_surface(ivec2 t, vec3 p, vec3 nrm, ivec2 offset, float h) {
    ivec2 q = t + offset;
    vec3 d = texelFetch(u_tsg_position, q, 0).xyz - p;
    float atlas = length(vec2(offset));
    if (length(d) > 1.5 * atlas * h || abs(dot(d, nrm)) > 0.25 * atlas * h) return false;
    return dot(texelFetch(u_tsg_normal, q, 0).xyz, nrm) >= 0.9;
}

#endif
