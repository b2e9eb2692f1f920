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

vec4 lc_facing_side(vec4 front, vec3 back, vec4 axis, vec3 travel) {
    float along = dot(axis.xyz, travel);
    float w_front = lc_two_sided(axis.w) ? clamp(0.5 - along, 0.0, 1.0) : clamp(1.0 - 2.0 * along, 0.0, 1.0);
    return vec4(mix(back, front.rgb, w_front), front.a);
}

#endif
