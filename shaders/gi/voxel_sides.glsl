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

vec4 lc_facing_side(vec4 front, vec3 back, vec4 axis, vec3 travel) {
    float along = dot(axis.xyz, travel);
    float w_front = axis.w < 0.3 ? clamp(0.5 - along, 0.0, 1.0) : clamp(1.0 - 2.0 * along, 0.0, 1.0);
    return vec4(mix(back, front.rgb, w_front), front.a);
}

#endif
