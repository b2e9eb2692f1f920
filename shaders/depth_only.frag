// Depth-only pass (VRLM camera depth maps, the per-pixel pre-pass). Built
// twice (engine/depth_pass.h): with LC_ALPHA_MASK for alpha-masked
// materials, whose cut-outs are holes; without it for opaque ones, where the
// stage does nothing and the rasterizer can skip it.
#ifdef LC_ALPHA_MASK
in vec2 v_uv0;

uniform vec4 u_base_color;
uniform float u_alpha_cutoff;
layout(binding = 0) uniform sampler2D u_base_color_tex;
#endif

void main() {
#ifdef LC_ALPHA_MASK
    if (u_base_color.a * texture(u_base_color_tex, v_uv0).a < u_alpha_cutoff) discard;
#endif
}
