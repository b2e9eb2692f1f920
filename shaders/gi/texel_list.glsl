// The compacted list of texels to trace this frame (binding 1). Each entry
// packs the texel and the parts to compute: x in bits 0-12, parts in bits
// 13-14 (1 diffuse, 2 specular), y in bits 16-31. The header is also the
// indirect dispatch command (groups of 64).
#ifndef LC_TEXEL_LIST_GLSL
#define LC_TEXEL_LIST_GLSL

layout(std430, binding = 1) LC_TEXEL_LIST_ACCESS buffer TexelList {
    uint u_dispatch[3];
    uint u_count;
    uint u_count_diffuse;
    uint u_count_specular;
    uint u_list_pad[2];
    uint u_texels[];
};

uint lc_pack_texel(ivec2 t, uint parts) { return uint(t.x) | (parts << 13) | (uint(t.y) << 16); }
ivec2 lc_texel_of(uint entry) { return ivec2(entry & 0x1fffu, entry >> 16); }
uint lc_parts_of(uint entry) { return (entry >> 13) & 3u; }

#endif
