// Depth-only pass (VRLM camera depth maps): alpha-masked cut-outs are holes.
in vec2 v_uv0;

uniform vec4 u_base_color;
uniform int u_alpha_mask;
uniform float u_alpha_cutoff;
layout(binding = 0) uniform sampler2D u_base_color_tex;

void main() {
    if (u_alpha_mask == 1 && u_base_color.a * texture(u_base_color_tex, v_uv0).a < u_alpha_cutoff) discard;
}
