// Shadow-map pass. Directional and spot maps keep the rasterized depth; point
// light cube maps store the linear distance to the light divided by its far
// plane, so all six faces compare the same quantity.
in vec3 v_world;
in vec2 v_uv0;

uniform int u_linear_depth;        // 1 for point-light cube faces
uniform vec3 u_light_position;
uniform float u_far;
uniform vec4 u_base_color;
uniform int u_alpha_mask;
uniform float u_alpha_cutoff;
layout(binding = 0) uniform sampler2D u_base_color_tex;

void main() {
    if (u_alpha_mask == 1 && u_base_color.a * texture(u_base_color_tex, v_uv0).a < u_alpha_cutoff) discard;
    if (u_linear_depth == 1) gl_FragDepth = clamp(length(v_world - u_light_position) / u_far, 0.0, 1.0);
    else gl_FragDepth = gl_FragCoord.z;
}
