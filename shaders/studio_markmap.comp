// Studio, Markmap panel: the R8UI Markmap (bit 0 = needs specular, bit 1 =
// needs diffuse) as colours per bit, and the texel count of each bit pattern
// (one atomic add per work group).
layout(local_size_x = 8, local_size_y = 8) in;

layout(r8ui, binding = 0) uniform readonly uimage2D u_markmap;
layout(rgba8, binding = 1) uniform writeonly image2D u_out;
layout(binding = 0) uniform sampler2D u_tsg_position;   // w = validity

layout(std430, binding = 0) buffer Counts {
    uint specular_only;
    uint diffuse_only;
    uint both;
    uint valid;
} u_counts;

uniform int u_resolution;

shared uint s_counts[4];

const vec3 kEmpty = vec3(0.0);
const vec3 kUnmarked = vec3(0.16);
const vec3 kSpecular = vec3(0.25, 0.6, 1.0);
const vec3 kDiffuse = vec3(1.0, 0.6, 0.15);
const vec3 kBoth = vec3(1.0, 0.3, 0.9);

void main() {
    if (gl_LocalInvocationIndex < 4u) s_counts[gl_LocalInvocationIndex] = 0u;
    barrier();
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (all(lessThan(t, ivec2(u_resolution)))) {
        uint m = imageLoad(u_markmap, t).r & 3u;
        bool valid = texelFetch(u_tsg_position, t, 0).w > 0.0;
        vec3 c = valid ? kUnmarked : kEmpty;
        if (m == 1u) { c = kSpecular; atomicAdd(s_counts[0], 1u); }
        else if (m == 2u) { c = kDiffuse; atomicAdd(s_counts[1], 1u); }
        else if (m == 3u) { c = kBoth; atomicAdd(s_counts[2], 1u); }
        if (valid) atomicAdd(s_counts[3], 1u);
        imageStore(u_out, t, vec4(c, 1.0));
    }
    barrier();
    if (gl_LocalInvocationIndex == 0u) {
        if (s_counts[0] > 0u) atomicAdd(u_counts.specular_only, s_counts[0]);
        if (s_counts[1] > 0u) atomicAdd(u_counts.diffuse_only, s_counts[1]);
        if (s_counts[2] > 0u) atomicAdd(u_counts.both, s_counts[2]);
        if (s_counts[3] > 0u) atomicAdd(u_counts.valid, s_counts[3]);
    }
}
