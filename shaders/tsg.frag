// Texture-space G-buffer, fragment stage: for the texel centre, the closest
// point of the triangle (the centre itself when it lies inside), and the
// surface data there. Validity (position.w): 1 = centre on the triangle,
// 0.5 = centre off it, data taken at the nearest surface point (edge texel);
// 0 = no surface (cleared). Depth keeps the best claim when several
// triangles touch a texel: centre inside first, then the nearest triangle.
flat in vec3 f_world[3];
flat in vec3 f_normal[3];
flat in vec2 f_uv0[3];
flat in vec2 f_uv1[3];
flat in vec4 f_bounds;

uniform vec4 u_base_color;
uniform float u_metallic;
uniform float u_roughness;
uniform vec3 u_emission;
uniform float u_resolution;
layout(binding = 0) uniform sampler2D u_base_color_tex;

layout(location = 0) out vec4 o_position;   // xyz world, w validity
layout(location = 1) out vec4 o_normal;     // xyz unit normal
layout(location = 2) out vec4 o_albedo;     // rgb base colour (linear), a coverage
layout(location = 3) out vec4 o_material;   // r roughness, g metallic
layout(location = 4) out vec4 o_emission;   // rgb emitted radiance

vec3 barycentric(vec2 p, vec2 a, vec2 b, vec2 c) {
    vec2 v0 = b - a, v1 = c - a, v2 = p - a;
    float d = v0.x * v1.y - v1.x * v0.y;
    if (abs(d) < 1e-20) return vec3(1.0, 0.0, 0.0);
    float v = (v2.x * v1.y - v1.x * v2.y) / d;
    float w = (v0.x * v2.y - v2.x * v0.y) / d;
    return vec3(1.0 - v - w, v, w);
}

vec2 closest_on_segment(vec2 p, vec2 a, vec2 b) {
    vec2 ab = b - a;
    float t = clamp(dot(p - a, ab) / max(dot(ab, ab), 1e-20), 0.0, 1.0);
    return a + t * ab;
}

void main() {
    vec2 centre = gl_FragCoord.xy;
    if (any(lessThan(centre, f_bounds.xy)) || any(greaterThan(centre, f_bounds.zw))) discard;
    vec3 bary = barycentric(centre, f_uv1[0], f_uv1[1], f_uv1[2]);
    bool inside = all(greaterThanEqual(bary, vec3(-1e-5)));
    float distance_px = 0.0;
    if (!inside) {
        vec2 c0 = closest_on_segment(centre, f_uv1[0], f_uv1[1]);
        vec2 c1 = closest_on_segment(centre, f_uv1[1], f_uv1[2]);
        vec2 c2 = closest_on_segment(centre, f_uv1[2], f_uv1[0]);
        float d0 = distance(centre, c0), d1 = distance(centre, c1), d2 = distance(centre, c2);
        vec2 best = d0 <= d1 && d0 <= d2 ? c0 : (d1 <= d2 ? c1 : c2);
        distance_px = min(d0, min(d1, d2));
        bary = clamp(barycentric(best, f_uv1[0], f_uv1[1], f_uv1[2]), 0.0, 1.0);
        bary /= max(bary.x + bary.y + bary.z, 1e-6);
    }
    vec3 world = bary.x * f_world[0] + bary.y * f_world[1] + bary.z * f_world[2];
    vec3 normal = normalize(bary.x * f_normal[0] + bary.y * f_normal[1] + bary.z * f_normal[2]);
    vec2 uv0 = bary.x * f_uv0[0] + bary.y * f_uv0[1] + bary.z * f_uv0[2];

    // Average the base colour over the texel's footprint: the gradient of uv0
    // per lightmap texel is constant over the triangle.
    vec2 e1 = f_uv1[1] - f_uv1[0], e2 = f_uv1[2] - f_uv1[0];
    vec2 t1 = f_uv0[1] - f_uv0[0], t2 = f_uv0[2] - f_uv0[0];
    float det = e1.x * e2.y - e2.x * e1.y;
    vec2 duv_dx = vec2(0.0), duv_dy = vec2(0.0);
    if (abs(det) > 1e-20) {
        duv_dx = (t1 * e2.y - t2 * e1.y) / det;
        duv_dy = (t2 * e1.x - t1 * e2.x) / det;
    }
    vec4 base = u_base_color * textureGrad(u_base_color_tex, uv0, duv_dx, duv_dy);

    gl_FragDepth = inside ? 0.0 : clamp(0.5 + 0.25 * distance_px, 0.5, 1.0);
    o_position = vec4(world, inside ? 1.0 : 0.5);
    o_normal = vec4(normal, 0.0);
    o_albedo = vec4(base.rgb, base.a);
    o_material = vec4(u_roughness, u_metallic, 0.0, 0.0);
    o_emission = vec4(u_emission, 0.0);
}
