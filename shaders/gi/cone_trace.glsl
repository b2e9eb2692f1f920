// Voxel cone tracing through the radiance volume: RGB is outgoing radiance
// premultiplied by opacity, A is opacity. Level 0 keeps the front and back
// side of each voxel's surface (bindings 4, 22; side axes at 23, see
// gi/voxel_sides.glsl); coarser levels are anisotropic, one volume per travel
// direction, the two of each axis side by side in one texture (x, y, z at
// bindings 14..16, their level 0 = volume level 1; layout in
// gi/light_injection.h, AnisoLayout): the mip chain stands for the sparse
// octree of the paper. Used by the lightmap pass
// and by the per-pixel screen-vct reference, so both trace identical cones.
#ifndef LC_CONE_TRACE_GLSL
#define LC_CONE_TRACE_GLSL

#ifndef LC_MAX_CONES
#define LC_MAX_CONES 32
#endif

#include "common/brdf.glsl"   // lc_specular_cap_tan
#include "common/color.glsl"
#include "gi/voxel_sides.glsl"

layout(binding = 4) uniform sampler3D u_radiance;          // level 0, front sides
layout(binding = 22) uniform sampler3D u_radiance_back;    // level 0, back sides
layout(binding = 23) uniform sampler3D u_voxel_side_axis;  // the voxels' side axes
layout(binding = 14) uniform sampler3D u_radiance_aniso[3];   // +axis | gap | -axis along each axis
layout(binding = 19) uniform sampler3D u_occupancy;        // levels 1..: 1 where a cell holds matter

uniform vec3 u_grid_origin;      // world position of the volume's min corner
uniform float u_grid_size;       // world edge length of the cubic volume
uniform float u_voxel_size;      // u_grid_size / resolution
uniform float u_max_lod;         // last mip level
uniform float u_step;            // step as a fraction of the cone diameter
uniform int u_skip_empty;        // 1: step over empty samples (lc_may_hold_matter)
uniform float u_normal_offset;   // start offset along the normal, in voxels
uniform int u_cone_count;
uniform float u_cone_tan;        // tan(half aperture) of the diffuse cones
uniform vec4 u_cones[LC_MAX_CONES];   // tangent-space unit directions (z = normal), w = weight
uniform int u_aniso_half;        // one direction's texels per edge at aniso level 0
uniform int u_aniso_gap;         // empty texels between the two directions there
uniform mat3 u_l1_fit;           // directional specular: inverse scatter of the cone directions (directional_fit_matrix)

// Duff et al. 2017: a continuous orthonormal basis around n.
mat3 lc_tangent_frame(vec3 n) {
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float b = n.x * n.y * a;
    vec3 t = vec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
    vec3 bt = vec3(b, s + n.y * n.y * a, -n.y);
    return mat3(t, bt, n);
}

// One travel direction's volume at `level`: trilinear, but at least as
// opaque as the cell the point lies in (the colour stays the filtered one, so
// the result stays smooth). Trilinear filtering alone dilutes a wall with the
// empty cells beside it (a wall with nothing behind it reads about 0.75
// opaque): a cone crossing it in two steps kept a quarter of its weight and
// left through it, so closed rooms lost light at every gather. (Letting the
// cell's own colour take over as well leaked a little less into a side room,
// 4.0 against 4.5 %, but showed every coarse cell as a block.)
vec4 lc_with_cell(vec4 filtered, vec4 cell) {
    float alpha = max(filtered.a, cell.a);
    return vec4(filtered.a > 1e-6 ? filtered.rgb * (alpha / filtered.a) : cell.rgb, alpha);
}

// The cell of whole level `l` of the anisotropic volumes (their level 0 is
// the grid's level 1) holding uvw, read exactly: one texel, no filtering.
// The size comes from the grid, not textureSize(): llvmpipe answers that
// query with one level for a whole SIMD group, so lanes at other levels got
// another cell and a texel's value depended on which texels were traced with
// it.
ivec3 lc_cell_index(vec3 uvw, float l) {
    float size = max(floor(u_grid_size / u_voxel_size + 0.5) * exp2(-(l + 1.0)), 1.0);
    return ivec3(floor(clamp(uvw, 0.0, 0.99999) * size));
}

// The travel direction `negative ? -axis : +axis` at `level` of the
// anisotropic mips: the coordinate along `axis` moves into that direction's
// half of the shared texture. `axis` must be a constant (sampler index).
vec4 lc_sample_aniso(int axis, bool negative, vec3 uvw, float level) {
    float l = round(level);
    ivec3 c = lc_cell_index(uvw, l);
    int offset = negative ? u_aniso_half + u_aniso_gap : 0;
    c[axis] += offset >> int(l);
    vec3 p = uvw;
    p[axis] = (uvw[axis] * float(u_aniso_half) + float(offset)) / float(2 * u_aniso_half + u_aniso_gap);
    return lc_with_cell(textureLod(u_radiance_aniso[axis], p, level), texelFetch(u_radiance_aniso[axis], c, int(l)));
}

// Level 0 as a cone travelling along `dir` sees it: each voxel's side facing it.
vec4 lc_sample_base(vec3 uvw, vec3 dir) {
    return lc_facing_side(textureLod(u_radiance, uvw, 0.0), textureLod(u_radiance_back, uvw, 0.0).rgb,
                          textureLod(u_voxel_side_axis, uvw, 0.0), dir);
}

// The volume as seen by a cone travelling along `dir`, at level `lod`.
vec4 lc_sample_volume(vec3 uvw, float lod, vec3 dir) {
    if (lod <= 0.0) return lc_sample_base(uvw, dir);
    float level = max(lod - 1.0, 0.0);
    vec3 w = dir * dir;
    vec4 x = lc_sample_aniso(0, dir.x < 0.0, uvw, level);
    vec4 y = lc_sample_aniso(1, dir.y < 0.0, uvw, level);
    vec4 z = lc_sample_aniso(2, dir.z < 0.0, uvw, level);
    // Each axis volume's transmittance is what a ray along that axis keeps,
    // and a ray crossing a wall obliquely crosses it along every axis at once,
    // so transmittances combine as a weighted geometric mean: optical depths
    // add, tau = sum w_i sigma_i with sigma_i = -ln(1 - alpha_i). (The
    // arithmetic mean left a wall crossed at 45 degrees half transparent:
    // cones in a closed box lost a third of the light they should gather.)
    // The colour is that medium's: each axis's own colour weighted by its
    // part of the optical depth, w_i sigma_i. Weighted by w_i alpha_i instead,
    // a lit face seen edge-on in one axis volume (opaque in 1/16 of its
    // columns) counted nearly as much as the dark face that stops the ray in
    // another: light leaked through walls (a side room behind a 4.3-voxel
    // wall got 4.5 % of the lit room's light, now 2.8 %).
    vec3 t = max(vec3(1.0) - vec3(x.a, y.a, z.a), vec3(1e-4));
    vec3 depth = -w * log(t);
    float tau = depth.x + depth.y + depth.z;
    float alpha = 1.0 - exp(-tau);
    vec3 rgb = depth.x * (x.a > 1e-6 ? x.rgb / x.a : vec3(0.0)) + depth.y * (y.a > 1e-6 ? y.rgb / y.a : vec3(0.0)) +
               depth.z * (z.a > 1e-6 ? z.rgb / z.a : vec3(0.0));
    vec4 coarse = vec4(tau > 1e-6 ? rgb * (alpha / tau) : vec3(0.0), alpha);
    return lod < 1.0 ? mix(lc_sample_base(uvw, dir), coarse, lod) : coarse;
}

// Where a cone's sample at distance d lies and what it reads (see
// lc_trace_cone_from for the clearance and the lift).
struct LcConeSample {
    vec3 uvw;         // volume coordinate
    float lod;        // level (grid levels: 0 = voxels)
    float diameter;   // footprint, capped by the clearance
};

const float LC_CLEARANCE_COS = 0.7;
const float LC_CLEAR_CELLS = 1.5;
LcConeSample lc_cone_sample_at(vec3 origin, vec3 dir, float tan_half, float d, vec3 surface_p, vec3 surface_n,
                               bool has_surface, bool lift) {
    float diameter = max(u_voxel_size, 2.0 * tan_half * d);
    vec3 q = origin + dir * d;
    float h = dot(q - surface_p, surface_n);
    if (has_surface) {
        // The coarsest whole level whose cell clears the plane from the
        // highest point this sample may be lifted to.
        float reach = lift ? h + d : h;
        float clear_cells = max((reach - u_voxel_size) / LC_CLEAR_CELLS, u_voxel_size) / u_voxel_size;
        float cell = exp2(ceil(log2(diameter / u_voxel_size)));
        if (cell > clear_cells) diameter = u_voxel_size * exp2(floor(log2(clear_cells)));
    }
    float lod = log2(diameter / u_voxel_size);
    if (lift && lod > 0.0) {
        float need = LC_CLEAR_CELLS * u_voxel_size * exp2(ceil(min(lod, u_max_lod))) + u_voxel_size;
        if (h < need) q += surface_n * (need - h);
    }
    return LcConeSample((q - u_grid_origin) / u_grid_size, lod, diameter);
}

bool lc_inside_volume(vec3 uvw) {
    return all(greaterThanEqual(uvw, vec3(0.0))) && all(lessThanEqual(uvw, vec3(1.0)));
}

// Whether a sample at `lod` may read anything but empty texels. u_occupancy
// (shaders/voxel_occupancy.comp) is laid out and filtered as one direction
// of the anisotropic mips, so this fetch weighs the cells the sample's
// fetches weigh (its exact cell among them); at level 1 it also covers level
// 0's voxels, which lie within a cell of the point. An empty sample adds
// nothing, so skipping it leaves the result unchanged.
bool lc_may_hold_matter(vec3 uvw, float lod) {
    return textureLod(u_occupancy, uvw, max(min(lod, u_max_lod) - 1.0, 0.0)).r > 0.0;
}

// Front-to-back accumulation along one cone. Returns premultiplied radiance
// in rgb and accumulated occlusion in a.
//
// `surface_p`, `surface_n`: the surface the cone leaves (n = 0: none). A sample
// at level L filters cells 2^L voxels wide (trilinear: about one cell either
// side), so near its origin a cone's footprint takes in the surface it leaves:
// a lit floor sees its own light, a dark ceiling is blocked by its own voxels.
// A trilinear sample at height h reads cells whose centres lie up to one cell
// below it, and such a cell reaches half a cell further down: the sample
// clears the surface when h >= 1.5 cells + one voxel of surface thickness
// (LC_CLEAR_CELLS). Two ways to get there, both bounded:
// - oblique cones (axis more than ~45 degrees off the normal, dot(dir, n) <=
//   LC_CLEARANCE_COS) lift the sample along the normal, by at most the
//   distance it has travelled (the cone bends by 45 degrees at most): their
//   footprint grows faster than their height;
// - every cone samples no coarser a level than clears the plane at the height
//   it may reach, with steps to match.
// Unbounded lifts moved samples a whole coarse cell further out, past thin
// walls and ceilings: light leaked in (leak test 0.027) and, in a closed
// box, cones left through the ceiling (the furnace gathered 64 % of Le).
// Samples in empty space (two thirds of builtin:cornell's) cost one fetch of
// u_occupancy instead of a full sample: the inner loop steps over them as
// the outer one would, so the result is the same.
vec4 lc_trace_cone_from(vec3 origin, vec3 dir, float tan_half, float max_distance, vec3 surface_p, vec3 surface_n) {
    vec3 color = vec3(0.0);
    float occlusion = 0.0;
    float d = u_voxel_size;
    bool has_surface = dot(surface_n, surface_n) > 0.0;
    bool lift = has_surface && dot(dir, surface_n) <= LC_CLEARANCE_COS;
    while (d < max_distance && occlusion < 0.995) {
        LcConeSample at = lc_cone_sample_at(origin, dir, tan_half, d, surface_p, surface_n, has_surface, lift);
        while (u_skip_empty == 1 && d < max_distance && lc_inside_volume(at.uvw) &&
               !lc_may_hold_matter(at.uvw, at.lod)) {
            d += at.diameter * u_step;
            at = lc_cone_sample_at(origin, dir, tan_half, d, surface_p, surface_n, has_surface, lift);
        }
        if (d >= max_distance || !lc_inside_volume(at.uvw)) break;
        vec4 s = lc_sample_volume(at.uvw, min(at.lod, u_max_lod), dir);
        float step_len = at.diameter * u_step;
        // Samples overlap when steps are shorter than the footprint: correct
        // opacity for the step length so the result does not depend on u_step.
        float a = clamp(s.a, 0.0, 1.0);
        float corrected = 1.0 - pow(1.0 - min(a, 0.9999), step_len / at.diameter);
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
// `directional` (docs/gi.md, directional specular): the same cones' incident
// luminance as Y(w) ~ Y (1 + u.(w - 2n/3)), a least-squares fit over the cones
// (u_l1_fit: the inverse of their tangent-space scatter): w = Y, the fit at
// 2n/3, the cosine-weighted mean direction, where a linear field's value is
// the cosine-weighted mean, i.e. the luminance of the diffuse RGB; xyz = u in
// world space.
vec3 lc_trace_diffuse_directional(vec3 p, vec3 n, out float buried, out vec4 directional) {
    mat3 frame = lc_tangent_frame(n);
    vec3 origin = p + n * (u_voxel_size * u_normal_offset);
    float max_distance = u_grid_size * 1.7320508;
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    float solid = 0.0, lum = 0.0;   // sums over cones of w and w Y
    vec3 lum_dir = vec3(0.0);       // of w Y (c - n/2), tangent space
    vec3 dir_sum = vec3(0.0);       // of w (c - n/2)
    buried = 1.0;
    for (int i = 0; i < u_cone_count; ++i) {
        vec3 dir = frame * u_cones[i].xyz;
        vec4 r = lc_trace_cone_from(origin, dir, u_cone_tan, max_distance, p, n);
        float w = u_cones[i].w * max(u_cones[i].z, 0.0);
        sum += r.rgb * w;
        weight += w;
        float y = lc_luminance(r.rgb);
        vec3 centred = u_cones[i].xyz - vec3(0.0, 0.0, 0.5);
        solid += u_cones[i].w;
        lum += u_cones[i].w * y;
        lum_dir += u_cones[i].w * y * centred;
        dir_sum += u_cones[i].w * centred;
        vec3 first = (origin + dir * u_voxel_size - u_grid_origin) / u_grid_size;
        buried = min(buried, textureLod(u_radiance, first, 0.0).a);
    }
    // Least squares with a free intercept: the gradient from the covariance
    // of Y and the cone directions, the value at 2n/3 (centred: n/6) from the
    // mean. A strongly one-sided field could put it near 0: keep it a part
    // of the mean (u then saturates instead of blowing up).
    float mean_y = solid > 0.0 ? lum / solid : 0.0;
    vec3 gradient = u_l1_fit * ((lum_dir - mean_y * dir_sum) / max(solid, 1e-8));
    float at_anchor = max(mean_y + dot(gradient, vec3(0.0, 0.0, 1.0 / 6.0) - dir_sum / max(solid, 1e-8)), 0.25 * mean_y);
    vec3 u = at_anchor > 1e-8 ? frame * (gradient / at_anchor) : vec3(0.0);
    directional = vec4(u, at_anchor);
    return weight > 0.0 ? sum / weight : vec3(0.0);
}

vec3 lc_trace_diffuse(vec3 p, vec3 n, out float buried) {
    vec4 unused;
    return lc_trace_diffuse_directional(p, n, buried, unused);
}

// Specular: one cone along the mirror direction, aperture from roughness;
// the luminance of what it gathers.
float lc_trace_specular(vec3 p, vec3 n, vec3 v, float roughness) {
    vec3 r = reflect(-v, n);
    float tan_half = lc_specular_cap_tan(roughness);
    vec3 origin = p + n * (u_voxel_size * u_normal_offset);
    vec4 s = lc_trace_cone_from(origin, r, tan_half, u_grid_size * 1.7320508, p, n);
    return lc_luminance(s.rgb);
}

// Both parts for one surface point: what the lightmap stores for a texel.
vec4 lc_trace_texel_gi(vec3 p, vec3 n, vec3 v, float roughness) {
    float buried;
    vec3 diffuse = lc_trace_diffuse(p, n, buried);
    return vec4(diffuse, lc_trace_specular(p, n, v, roughness));
}

#endif
