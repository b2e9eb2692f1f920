// The page's shadow-map pass, as shaders/shadow_depth.frag: directional and
// spot maps keep rasterized depth; point-light cube faces store the linear
// distance to the light over its far plane.
precision highp float;

in vec3 v_world;
in vec2 v_uv0;

uniform int u_linear_depth;
uniform vec3 u_light_position;
uniform float u_far;
uniform vec4 u_base_color;
uniform int u_alpha_mask;
uniform float u_alpha_cutoff;
uniform sampler2D u_base_color_tex;

void main() {
    if (u_alpha_mask == 1 && u_base_color.a * texture(u_base_color_tex, v_uv0).a < u_alpha_cutoff) discard;
    if (u_linear_depth == 1) gl_FragDepth = clamp(length(v_world - u_light_position) / u_far, 0.0, 1.0);
    else gl_FragDepth = gl_FragCoord.z;
}
