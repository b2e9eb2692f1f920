// Studio, 3D view: the native reference client's linear HDR frame to 8-bit
// display values (exposure + sRGB, shaders/common/color.glsl).
#include "common/color.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 0) uniform sampler2D u_hdr;
layout(rgba8, binding = 0) uniform writeonly image2D u_out;

uniform ivec2 u_size;
uniform float u_exposure;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, u_size))) return;
    imageStore(u_out, p, vec4(lc_display(max(texelFetch(u_hdr, p, 0).rgb, vec3(0.0)), u_exposure), 1.0));
}
