// Compacts the texels the Markmap marks into a list and writes the indirect
// dispatch size, so the cone tracer's cost follows the marked count, not the
// lightmap size.
#define LC_TEXEL_LIST_ACCESS
#include "gi/texel_list.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

layout(r8ui, binding = 0) uniform readonly uimage2D u_markmap;   // bit 0 specular, bit 1 diffuse

uniform int u_resolution;

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(t, ivec2(u_resolution)))) return;
    uint mark = imageLoad(u_markmap, t).r;
    if (mark == 0u) return;
    uint parts = ((mark & 2u) != 0u ? 1u : 0u) | ((mark & 1u) != 0u ? 2u : 0u);
    uint slot = atomicAdd(u_count, 1u);
    if ((parts & 1u) != 0u) atomicAdd(u_count_diffuse, 1u);
    if ((parts & 2u) != 0u) atomicAdd(u_count_specular, 1u);
    u_texels[slot] = lc_pack_texel(t, parts);
    atomicMax(u_dispatch[0], (slot + 64u) / 64u);
}
