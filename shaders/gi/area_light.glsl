// Emissive surfaces as area lights (gi/area_light_set.h): the irradiance a
// planar one-sided emitter of radiance L gives a point, from Lambert's
// formula for polygons (exact at any distance once each triangle is clipped
// to the receiver's upper hemisphere), times the visibility of the emitter's
// centre from the shadow cube rendered there. One include for the lightmap
// trace, the light injection and the per-pixel screen-vct path, so the three
// agree. The CPU copy is polygon_irradiance() in gi/area_lights.cpp.
#ifndef LC_AREA_LIGHT_GLSL
#define LC_AREA_LIGHT_GLSL

#define LC_MAX_AREA_LIGHTS 16

struct LcAreaLight {
    vec4 normal_first;     // xyz emitting normal, w first vertex index
    vec4 radiance_count;   // rgb emitted radiance, w vertex count (3 per triangle)
    vec4 shadow_origin;    // xyz shadow cube centre, w cube layer (-1: no shadow)
    vec4 shadow_params;    // x far plane, y texel size per unit distance
};

layout(std430, binding = 6) readonly buffer LcAreaLightBlock {
    ivec4 u_area_light_count;
    LcAreaLight u_area_lights[LC_MAX_AREA_LIGHTS];
    vec4 u_area_vertices[];
};
layout(binding = 21) uniform samplerCubeArrayShadow u_area_shadow;

int lc_area_light_count() { return u_area_light_count.x; }

// Twice the projected solid angle of a polygon above the horizon of (p, n):
// sum of edge angle * dot(n, unit edge normal), the angle from atan (exact
// for the small angles of distant emitters).
float lc_polygon_form(vec3 q[4], int count, vec3 p, vec3 n) {
    float sum = 0.0;
    for (int i = 0; i < count; ++i) {
        vec3 a = normalize(q[i] - p);
        vec3 b = normalize(q[(i + 1) % count] - p);
        vec3 c = cross(a, b);
        float s = length(c);
        if (s > 0.0) sum += atan(s, dot(a, b)) / s * dot(n, c);
    }
    return abs(sum);
}

// One triangle's unoccluded irradiance factor (irradiance / L).
float lc_triangle_form(vec3 t0, vec3 t1, vec3 t2, vec3 p, vec3 n) {
    vec3 tri[3] = vec3[3](t0, t1, t2);
    vec3 q[4];
    int count = 0;
    // Clip against the tangent plane (the cosine turns negative below it).
    for (int i = 0; i < 3; ++i) {
        vec3 a = tri[i], b = tri[(i + 1) % 3];
        float da = dot(n, a - p), db = dot(n, b - p);
        if (da >= 0.0 && count < 4) q[count++] = a;
        if ((da >= 0.0) != (db >= 0.0) && count < 4) q[count++] = a + (b - a) * (da / (da - db));
    }
    return count < 3 ? 0.0 : 0.5 * lc_polygon_form(q, count, p, n);
}

// Irradiance at p (normal n) from area light i, ignoring occlusion.
vec3 lc_area_light_unoccluded(int i, vec3 p, vec3 n) {
    LcAreaLight light = u_area_lights[i];
    int first = int(light.normal_first.w + 0.5);
    int count = int(light.radiance_count.w + 0.5);
    if (count < 3 || dot(light.normal_first.xyz, p - u_area_vertices[first].xyz) <= 0.0) return vec3(0.0);   // behind it
    float form = 0.0;
    for (int v = first; v + 2 < first + count; v += 3)
        form += lc_triangle_form(u_area_vertices[v].xyz, u_area_vertices[v + 1].xyz, u_area_vertices[v + 2].xyz, p, n);
    return light.radiance_count.rgb * form;
}

// Fraction of area light i's centre seen from p (1 = unshadowed), the
// point-light test of common/shadow_test.glsl: normal offset by about one
// shadow texel against acne.
float lc_area_light_visibility(int i, vec3 p, vec3 n) {
    LcAreaLight light = u_area_lights[i];
    float layer = light.shadow_origin.w;
    if (layer < 0.0) return 1.0;
    vec3 to_light = light.shadow_origin.xyz - p;
    float distance = max(length(to_light), 1e-12);
    float n_dot_l = clamp(dot(n, to_light / distance), 0.0, 1.0);
    float texel = light.shadow_params.y * distance;
    vec3 q = p + n * texel * (1.5 + 2.0 * sqrt(1.0 - n_dot_l * n_dot_l));
    vec3 d = q - light.shadow_origin.xyz;
    float far_plane = light.shadow_params.x;
    float ref = length(d) / far_plane - 0.5 * texel / far_plane;
    return texture(u_area_shadow, vec4(d, layer), ref);
}

// Total irradiance at a surface point from every area light, shadowed.
vec3 lc_area_irradiance(vec3 p, vec3 n) {
    vec3 e = vec3(0.0);
    for (int i = 0; i < lc_area_light_count(); ++i) {
        vec3 u = lc_area_light_unoccluded(i, p, n);
        if (any(greaterThan(u, vec3(0.0)))) e += u * lc_area_light_visibility(i, p, n);
    }
    return e;
}

#endif
