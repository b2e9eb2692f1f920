// Voxel cone tracing through the radiance volume: RGB is outgoing radiance
// premultiplied by opacity, A is opacity. Level 0 (binding 4) is isotropic;
// coarser levels are anisotropic, one volume per travel direction (+x, -x,
// +y, -y, +z, -z at bindings 14..19, their level 0 = volume level 1): the mip
// chain stands for the sparse octree of the paper. Used by the lightmap pass
// and by the per-pixel screen-vct reference, so both trace identical cones.
#ifndef LC_CONE_TRACE_GLSL
#define LC_CONE_TRACE_GLSL

#ifndef LC_MAX_CONES
#define LC_MAX_CONES 32
#endif

layout(binding = 4) uniform sampler3D u_radiance;
layout(binding = 14) uniform sampler3D u_radiance_aniso[6];

uniform vec3 u_grid_origin;      // world position of the volume's min corner
uniform float u_grid_size;       // world edge length of the cubic volume
uniform float u_voxel_size;      // u_grid_size / resolution
uniform float u_max_lod;         // last mip level
uniform float u_step;            // step as a fraction of the cone diameter
uniform float u_normal_offset;   // start offset along the normal, in voxels
uniform int u_cone_count;
uniform float u_cone_tan;        // tan(half aperture) of the diffuse cones
uniform vec4 u_cones[LC_MAX_CONES];   // tangent-space unit directions (z = normal), w = weight

// Duff et al. 2017: a continuous orthonormal basis around n.
mat3 lc_tangent_frame(vec3 n) {
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float b = n.x * n.y * a;
    vec3 t = vec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
    vec3 bt = vec3(b, s + n.y * n.y * a, -n.y);
    return mat3(t, bt, n);
}

// The volume as seen by a cone travelling along `dir`, at level `lod`.
vec4 lc_sample_volume(vec3 uvw, float lod, vec3 dir) {
    if (lod <= 0.0) return textureLod(u_radiance, uvw, 0.0);
    float level = max(lod - 1.0, 0.0);
    vec3 w = dir * dir;
    vec4 x = dir.x >= 0.0 ? textureLod(u_radiance_aniso[0], uvw, level) : textureLod(u_radiance_aniso[1], uvw, level);
    vec4 y = dir.y >= 0.0 ? textureLod(u_radiance_aniso[2], uvw, level) : textureLod(u_radiance_aniso[3], uvw, level);
    vec4 z = dir.z >= 0.0 ? textureLod(u_radiance_aniso[4], uvw, level) : textureLod(u_radiance_aniso[5], uvw, level);
    vec4 coarse = w.x * x + w.y * y + w.z * z;
    return lod < 1.0 ? mix(textureLod(u_radiance, uvw, 0.0), coarse, lod) : coarse;
}

// Front-to-back accumulation along one cone. Returns premultiplied radiance
// in rgb and accumulated occlusion in a.
//
// `surface_p`, `surface_n`: the surface the cone leaves (n = 0: none). A sample
// at level L filters cells 2^L voxels wide, so an oblique cone's footprint
// soon takes in the surface's own voxels (a floor's cones see the floor, lit
// or dark, and stop there). Oblique cones (axis more than ~45 degrees off the
// normal, dot(dir, n) <= LC_CLEARANCE_COS) lift each sample along the normal
// until its filtered footprint (one cell plus one voxel of surface thickness)
// stays above the surface's tangent plane. The cones near the normal are left
// alone: their cone clears the plane by geometry, only the mip filter touches
// it, and lifting them too lets their coarse samples, next to a thin wall,
// average in the other side's voxels (the leak test rises from 0.019 to 0.027).
const float LC_CLEARANCE_COS = 0.7;
vec4 lc_trace_cone_from(vec3 origin, vec3 dir, float tan_half, float max_distance, vec3 surface_p, vec3 surface_n) {
    vec3 color = vec3(0.0);
    float occlusion = 0.0;
    float d = u_voxel_size;
    bool clear_surface = dot(surface_n, surface_n) > 0.0 && dot(dir, surface_n) <= LC_CLEARANCE_COS;
    while (d < max_distance && occlusion < 0.995) {
        float diameter = max(u_voxel_size, 2.0 * tan_half * d);
        float lod = log2(diameter / u_voxel_size);
        vec3 q = origin + dir * d;
        if (clear_surface && lod > 0.0) {
            float cell = u_voxel_size * exp2(ceil(min(lod, u_max_lod)));
            float need = cell + u_voxel_size;
            float h = dot(q - surface_p, surface_n);
            if (h < need) q += surface_n * (need - h);
        }
        vec3 uvw = (q - u_grid_origin) / u_grid_size;
        if (any(lessThan(uvw, vec3(0.0))) || any(greaterThan(uvw, vec3(1.0)))) break;
        vec4 s = lc_sample_volume(uvw, min(lod, u_max_lod), dir);
        float step_len = diameter * u_step;
        // Samples overlap when steps are shorter than the footprint: correct
        // opacity for the step length so the result does not depend on u_step.
        float a = clamp(s.a, 0.0, 1.0);
        float corrected = 1.0 - pow(1.0 - min(a, 0.9999), step_len / diameter);
        vec3 c = a > 1e-6 ? s.rgb * (corrected / a) : vec3(0.0);
        color += (1.0 - occlusion) * c;
        occlusion += (1.0 - occlusion) * corrected;
        d += step_len;
    }
    return vec4(color, occlusion);
}

vec4 lc_trace_cone(vec3 origin, vec3 dir, float tan_half, float max_distance) {
    return lc_trace_cone_from(origin, dir, tan_half, max_distance, origin, vec3(0.0));
}

// Diffuse: irradiance / pi over the hemisphere from u_cone_count cones, each
// weighted by its cosine, normalised so a uniform radiance L gives L.
// `buried` is the smallest first-step opacity over the cones: near 1 when
// every cone starts blocked, i.e. the point lies inside or behind geometry.
vec3 lc_trace_diffuse(vec3 p, vec3 n, out float buried) {
    mat3 frame = lc_tangent_frame(n);
    vec3 origin = p + n * (u_voxel_size * u_normal_offset);
    float max_distance = u_grid_size * 1.7320508;
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    buried = 1.0;
    for (int i = 0; i < u_cone_count; ++i) {
        vec3 dir = frame * u_cones[i].xyz;
        vec4 r = lc_trace_cone_from(origin, dir, u_cone_tan, max_distance, p, n);
        float w = u_cones[i].w * max(u_cones[i].z, 0.0);
        sum += r.rgb * w;
        weight += w;
        vec3 first = (origin + dir * u_voxel_size - u_grid_origin) / u_grid_size;
        buried = min(buried, textureLod(u_radiance, first, 0.0).a);
    }
    return weight > 0.0 ? sum / weight : vec3(0.0);
}

// Specular: one cone along the mirror direction, aperture from roughness;
// the luminance of what it gathers.
float lc_trace_specular(vec3 p, vec3 n, vec3 v, float roughness) {
    vec3 r = reflect(-v, n);
    float alpha = roughness * roughness;
    float tan_half = clamp(alpha, 0.05, 1.0);
    vec3 origin = p + n * (u_voxel_size * u_normal_offset);
    vec4 s = lc_trace_cone_from(origin, r, tan_half, u_grid_size * 1.7320508, p, n);
    return dot(s.rgb, vec3(0.2126, 0.7152, 0.0722));
}

// Both parts for one surface point: what the lightmap stores for a texel.
vec4 lc_trace_texel_gi(vec3 p, vec3 n, vec3 v, float roughness) {
    float buried;
    vec3 diffuse = lc_trace_diffuse(p, n, buried);
    return vec4(diffuse, lc_trace_specular(p, n, v, roughness));
}

#endif
