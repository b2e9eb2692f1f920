// Shows the decoded lightmap frame as it arrived (L toggles): RGB half with
// the tone curve inverted and display-encoded, A half as grey (the
// directional_l1 layout's frame as it is: its gradient half is not curved).
precision highp float;

#include "common/brdf.glsl"
#include "common/color.glsl"
#include "common/indirect.glsl"
#include "common/lightmap_stream.glsl"

in vec2 v_uv;
uniform sampler2D u_lightmap_frame;
uniform float u_lightmap_size;
uniform vec2 u_tone;
uniform float u_exposure_ev;
uniform int u_directional;
out vec4 o_color;

void main() {
    if (u_directional == 1) {
        o_color = vec4(texture(u_lightmap_frame, v_uv).rgb, 1.0);
        return;
    }
    vec2 uv = vec2(fract(v_uv.x * 2.0), v_uv.y);
    vec4 lm = lc_sample_stream(u_lightmap_frame, uv, u_lightmap_size, u_tone.x, u_tone.y);
    vec3 c = v_uv.x < 0.5 ? lm.rgb : vec3(lm.a);
    o_color = vec4(lc_display(c, u_exposure_ev), 1.0);
}
