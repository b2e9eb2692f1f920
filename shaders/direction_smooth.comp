// Directional specular (docs/gi.md): the gradient u the cones give each texel,
// averaged over the texels within u_radius on the same surface
// (gi/same_surface.glsl) that are valid and not buried. Six cones through a
// coarse voxel grid make u jump from texel to texel much more than the light
// does (its part along the normal most: the cones span little along it),
// and those jumps cost stream bits. Reads the cones' u (never its own
// output, so repeated frames do not blur further); dilation fills the
// padding afterwards.
//
// Two dispatches of the same rule: every texel of the lightmap, or (a frame
// that traced a few) every texel within u_radius of a listed one, the only
// ones whose mean can have changed; a texel near several listed ones is
// written by each with the same value.
layout(local_size_x = 64) in;

#define LC_TEXEL_LIST_ACCESS readonly
#include "gi/texel_list.glsl"

layout(binding = 5) uniform sampler2D u_tsg_position;   // w = validity
layout(binding = 6) uniform sampler2D u_tsg_normal;
layout(rgba16f, binding = 0) uniform readonly image2D u_traced;   // xyz = u per texel, from the cones
layout(r8, binding = 1) uniform readonly image2D u_buried;
layout(rgba16f, binding = 2) uniform writeonly image2D u_smoothed;

#include "gi/same_surface.glsl"

uniform int u_resolution;
uniform int u_radius;      // texels; 0 copies
uniform bool u_from_list;  // the texel list's neighbourhoods, else every texel

bool lc_inside(ivec2 q) { return all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, ivec2(u_resolution))); }

bool lc_usable(ivec2 q) {
    return texelFetch(u_tsg_position, q, 0).w > 0.0 && imageLoad(u_buried, q).r < 0.5;
}

void lc_smooth(ivec2 t) {
    vec4 own = imageLoad(u_traced, t);
    float h = u_radius > 0 && lc_usable(t) ? lc_texel_world_size(t, u_resolution) : 0.0;
    if (h <= 0.0) {
        imageStore(u_smoothed, t, own);
        return;
    }
    vec3 p = texelFetch(u_tsg_position, t, 0).xyz;
    vec3 nrm = texelFetch(u_tsg_normal, t, 0).xyz;
    vec3 sum = own.xyz;
    float count = 1.0;
    for (int dy = -u_radius; dy <= u_radius; ++dy)
        for (int dx = -u_radius; dx <= u_radius; ++dx) {
            ivec2 q = t + ivec2(dx, dy);
            if ((dx == 0 && dy == 0) || !lc_inside(q)) continue;
            if (!lc_usable(q) || !lc_same_surface(t, p, nrm, ivec2(dx, dy), h)) continue;
            sum += imageLoad(u_traced, q).xyz;
            count += 1.0;
        }
    imageStore(u_smoothed, t, vec4(sum / count, own.w));
}

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (!u_from_list) {
        if (i >= uint(u_resolution * u_resolution)) return;
        lc_smooth(ivec2(int(i) % u_resolution, int(i) / u_resolution));
        return;
    }
    if (i >= u_count) return;
    uint entry = u_texels[i];
    if ((lc_parts_of(entry) & 1u) == 0u) return;   // only the diffuse pass writes u
    ivec2 t = lc_texel_of(entry);
    for (int dy = -u_radius; dy <= u_radius; ++dy)
        for (int dx = -u_radius; dx <= u_radius; ++dx)
            if (lc_inside(t + ivec2(dx, dy))) lc_smooth(t + ivec2(dx, dy));
}
