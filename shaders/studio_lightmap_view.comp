// Studio, Lightmap panel: RGB (irradiance / pi) or A (specular luminance) of
// the lightmap, exposure + sRGB, optionally with chart outlines: valid TSG
// texels next to an empty one (charts are separated by padding texels).
#include "common/color.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 0) uniform sampler2D u_lightmap;
layout(binding = 1) uniform sampler2D u_position;   // w = validity
layout(rgba8, binding = 0) uniform writeonly image2D u_out;

uniform int u_resolution;
uniform int u_mode;        // 0 RGB, 1 A
uniform float u_exposure;  // EV stops
uniform int u_outline;

bool valid_at(ivec2 t) {
    if (any(lessThan(t, ivec2(0))) || any(greaterThanEqual(t, ivec2(u_resolution)))) return false;
    return texelFetch(u_position, t, 0).w > 0.0;
}

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(t, ivec2(u_resolution)))) return;
    vec4 v = texelFetch(u_lightmap, t, 0);
    vec3 c = lc_display(u_mode == 0 ? max(v.rgb, vec3(0.0)) : vec3(max(v.a, 0.0)), u_exposure);
    if (u_outline != 0 && valid_at(t) &&
        !(valid_at(t + ivec2(1, 0)) && valid_at(t - ivec2(1, 0)) && valid_at(t + ivec2(0, 1)) &&
          valid_at(t - ivec2(0, 1))))
        c = vec3(1.0, 0.85, 0.0);
    imageStore(u_out, t, vec4(c, 1.0));
}
