// Starts dilation: a texel has a value when the TSG found surface there and
// the mask (the cone tracer's buried flags, or refinement's texels to
// replace) does not flag it. The result is kept between runs; a texel whose
// state differs from the last run's is counted, so the fill order
// (dilate_levels.comp) is rebuilt only when the mask or the charts changed.
layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 5) uniform sampler2D u_tsg_position;
layout(r8, binding = 1) uniform readonly image2D u_buried;
layout(r8, binding = 3) uniform image2D u_filled;   // the last run's seed, updated

layout(std430, binding = 2) buffer DilationCounts {
    uint u_changed;      // texels whose seed state changed
    uint u_list_count;   // dilate_levels.comp's entries so far
};

uniform int u_resolution;

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(t, ivec2(u_resolution)))) return;
    bool valid = texelFetch(u_tsg_position, t, 0).w > 0.0 && imageLoad(u_buried, t).r < 0.5;
    bool was = imageLoad(u_filled, t).r > 0.5;
    if (valid != was) {
        imageStore(u_filled, t, vec4(valid ? 1.0 : 0.0));
        atomicAdd(u_changed, 1u);
    }
}
