// The page's forward pass: the native forward.frag's direct light (same BRDF,
// light units and shadow test from shaders/common/) plus the streamed
// lightmap: albedo * RGB + fresnel * A (common/indirect.glsl; the
// directional_l1 layout: RGB's luminance and the gradient evaluated for this eye), then the
// display encoding of common/color.glsl.
precision highp float;
precision highp int;

#include "common/brdf.glsl"
#include "common/punctual_light.glsl"
#include "common/indirect.glsl"
#include "common/color.glsl"
#include "common/lightmap_stream.glsl"

#define LC_MAX_LIGHTS 16

layout(std140) uniform LightBlock {
    ivec4 u_light_count;
    LcLight u_lights[LC_MAX_LIGHTS];
};

#include "web/shadow_lookup.glsl"

in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv0;
in vec2 v_uv1;

uniform vec3 u_camera_position;
uniform vec4 u_base_color;
uniform float u_metallic;
uniform float u_roughness;
uniform vec3 u_emission;
uniform int u_alpha_mask;
uniform float u_alpha_cutoff;
uniform sampler2D u_base_color_tex;
uniform sampler2D u_lightmap_frame;   // the decoded 2N x N video frame (RGB | A, or RGB | u in directional_l1)
uniform int u_directional;            // the hello's frame_layout is directional_l1
uniform int u_gi;                     // 0: direct light only (benchmark), 1: with the lightmap
uniform float u_lightmap_size;
uniform vec2 u_tone;                  // exposure, white of the log1p curve
uniform float u_exposure_ev;
uniform int u_output;                 // 0 combined, 1 direct, 2 indirect

out vec4 o_color;

void main() {
    vec4 base = u_base_color * texture(u_base_color_tex, v_uv0);
    if (u_alpha_mask == 1 && base.a < u_alpha_cutoff) discard;
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;
    vec3 v = normalize(u_camera_position - v_world);

    vec3 direct = u_emission;
    for (int i = 0; i < LC_MAX_LIGHTS; ++i) {
        if (i >= u_light_count.x) break;
        LcLightSample s = lc_sample_light(u_lights[i], v_world);
        vec3 f = lc_brdf_cos(base.rgb, u_metallic, u_roughness, n, v, s.l);
        if (all(equal(f, vec3(0.0))) || all(equal(s.radiance, vec3(0.0)))) continue;
        direct += f * s.radiance * lc_shadow(u_lights[i], s, v_world, n);
    }

    vec3 indirect = vec3(0.0);
    if (u_gi == 1) {
        if (u_directional == 1) {
            vec3 u;
            vec4 gi = lc_sample_stream_directional(u_lightmap_frame, v_uv1, u_lightmap_size, u_tone.x, u_tone.y, u);
            indirect = lc_indirect_directional(base.rgb, u_metallic, u_roughness, n, v, gi.rgb, u);
        } else {
            vec4 gi = lc_sample_stream(u_lightmap_frame, v_uv1, u_lightmap_size, u_tone.x, u_tone.y);
            indirect = lc_indirect(base.rgb, u_metallic, n, v, gi);
        }
    }
    vec3 color = direct + indirect;
    if (u_output == 1) color = direct;
    else if (u_output == 2) color = indirect;
    o_color = vec4(lc_display(color, u_exposure_ev), 1.0);
}
