// Two-sided voxel radiance: each voxel keeps the radiance of the front side
// of its surface (along its side axis) and of the back side. A ray
// travelling along `travel` sees the side facing against it: the front when
// dot(axis, travel) < 0. Seen edge-on, a thin wall (two-sided voxel, w of the
// normal volume < 0.3) shows both sides half each; a one-sided voxel is the
// shell of a solid or an open sheet, whose front is what shows edge-on (its
// back is inside the solid), so it turns to its back only when seen clearly
// from behind. Premultiplied: both sides share the voxel's opacity (front.a).
#ifndef LC_VOXEL_SIDES_GLSL
#define LC_VOXEL_SIDES_GLSL

// A voxel whose faces cancel its mean normal below this length holds both
// sides of a thin wall (voxel_resolve.comp stores the length in w).
const float LC_TWO_SIDED_BELOW = 0.3;
bool lc_two_sided(float mean_normal_length) { return mean_normal_length < LC_TWO_SIDED_BELOW; }

// The voxel right behind voxel v's surface (against its side axis) holds a
// face turned the other way: v is one face of a solid thinner than two
// voxels (Sponza's 14 cm outer shell and 7 cm roofs in 30 cm voxels), split
// over two voxels (or one face here, both in the next voxel: a sloped roof
// crossing voxel layers). Its back is then that solid's inside, which no
// light reaches. (A surface merely meeting v there, such as a wall standing on a
// floor, does not count: treating those as thin let light through the foot
// of a dividing wall, 5.1 % against 4.5 % in the "[bias][leak]" side room.)
bool lc_solid_behind(sampler3D side_axes, ivec3 v, vec3 axis) {
    ivec3 behind = v - ivec3(round(axis));
    ivec3 size = textureSize(side_axes, 0);
    if (any(lessThan(behind, ivec3(0))) || any(greaterThanEqual(behind, size))) return false;
    // The solid's other face, facing the other way, or both its faces
    // (a two-sided voxel along the same axis); not a surface meeting this one.
    vec4 other = texelFetch(side_axes, behind, 0);
    return lc_two_sided(other.w) ? abs(dot(other.xyz, axis)) > 0.5 : dot(other.xyz, axis) < -0.5;
}

// How much of a voxel's surface a ray along the unit `travel` meets. The
// faces of a thin solid or a thin wall (two-sided, or with solid behind)
// are flat: seen edge-on they cover nothing, or the axis volumes of a
// coarse cell holding a slab that is sunlit outside and dark inside show
// the cell's rays along the slab half its lit side, and a dark room behind
// a thin shell sees it (Sponza's space between its shell and the building).
// Other voxels stay opaque from every side: a solid's shell, curved and
// mixed surfaces.
float lc_edge_on_coverage(sampler3D side_axes, ivec3 v, vec4 axis, vec3 travel) {
    if (dot(axis.xyz, axis.xyz) < 0.25) return 1.0;   // no side axis
    bool flat_thin = lc_two_sided(axis.w) || lc_solid_behind(side_axes, v, axis.xyz);
    return flat_thin ? abs(dot(axis.xyz, travel)) : 1.0;
}

vec4 lc_facing_side(vec4 front, vec3 back, vec4 axis, vec3 travel) {
    float along = dot(axis.xyz, travel);
    float w_front = lc_two_sided(axis.w) ? clamp(0.5 - along, 0.0, 1.0) : clamp(1.0 - 2.0 * along, 0.0, 1.0);
    return vec4(mix(back, front.rgb, w_front), front.a);
}

#endif
