// Starts dilation: a texel has a value when the TSG found surface there and
// the cone tracer did not flag it as buried.
layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 5) uniform sampler2D u_tsg_position;
layout(r8, binding = 1) uniform readonly image2D u_buried;
layout(r8, binding = 3) uniform writeonly image2D u_filled;

uniform int u_resolution;

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(t, ivec2(u_resolution)))) return;
    bool valid = texelFetch(u_tsg_position, t, 0).w > 0.0 && imageLoad(u_buried, t).r < 0.5;
    imageStore(u_filled, t, vec4(valid ? 1.0 : 0.0));
}
