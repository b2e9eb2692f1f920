// Studio, Voxels panel: one slice of a voxel volume at one mip level.
// Level 0 reads u_base; level L > 0 averages the six anisotropic volumes
// (three textures, two directions each) at their level L - 1 (they start at
// half resolution). Radiance is
// premultiplied by opacity, shown over black with exposure + sRGB.
#include "common/color.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 0) uniform sampler3D u_base;
layout(binding = 1) uniform sampler3D u_aniso[3];   // both directions of each axis (gi/light_injection.h)
layout(rgba8, binding = 0) uniform writeonly image2D u_out;

uniform int u_size;       // voxels per edge at this level
uniform int u_level;      // 0 = u_base
uniform int u_negative_offset;   // where each texture's -axis volume starts at level u_level - 1
uniform int u_mode;       // 0 colour (albedo or radiance), 1 opacity (alpha)
uniform int u_srgb;       // colour: 1 = albedo (already linear RGBA8), exposure ignored
uniform int u_axis;       // slice normal: 0 x, 1 y, 2 z
uniform int u_slice;
uniform float u_exposure;

vec4 fetch(ivec3 v) {
    if (u_level == 0) return texelFetch(u_base, v, 0);
    vec4 sum = vec4(0.0);
    sum += texelFetch(u_aniso[0], v, u_level - 1) + texelFetch(u_aniso[0], v + ivec3(u_negative_offset, 0, 0), u_level - 1);
    sum += texelFetch(u_aniso[1], v, u_level - 1) + texelFetch(u_aniso[1], v + ivec3(0, u_negative_offset, 0), u_level - 1);
    sum += texelFetch(u_aniso[2], v, u_level - 1) + texelFetch(u_aniso[2], v + ivec3(0, 0, u_negative_offset), u_level - 1);
    return sum / 6.0;
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, ivec2(u_size)))) return;
    int up = u_size - 1 - p.y;   // image rows run top-down; world +y up
    ivec3 v = u_axis == 0 ? ivec3(u_slice, up, p.x)
            : u_axis == 1 ? ivec3(p.x, u_slice, p.y)
                          : ivec3(p.x, up, u_slice);
    vec4 s = fetch(v);
    vec3 c;
    if (u_mode == 1) c = vec3(s.a);
    else if (u_srgb == 1) c = lc_linear_to_srgb(s.rgb);
    else c = lc_display(max(s.rgb, vec3(0.0)), u_exposure);
    // A faint checkerboard marks empty voxels, so the slice bounds stay visible.
    if (s.a <= 0.0) c = vec3(((p.x + p.y) & 1) == 0 ? 0.06 : 0.09);
    imageStore(u_out, p, vec4(c, 1.0));
}
