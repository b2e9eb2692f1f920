// While a light change settles, the streamed lightmap takes the computed
// values of the texels in view only (gi/streamed_lightmap.h); the others keep
// what the clients already have. Padding is dilated afterwards.
layout(local_size_x = 8, local_size_y = 8) in;

layout(r8ui, binding = 0) uniform readonly uimage2D u_in_view;
layout(rgba16f, binding = 1) uniform readonly image2D u_lightmap;
layout(rgba16f, binding = 2) uniform image2D u_streamed;
layout(rgba16f, binding = 3) uniform readonly image2D u_direction;
layout(rgba16f, binding = 4) uniform image2D u_streamed_direction;
layout(std430, binding = 0) buffer Changed { uint u_changed; };   // texels whose value changed

uniform int u_resolution;
uniform int u_with_direction;

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (t.x >= u_resolution || t.y >= u_resolution) return;
    if (imageLoad(u_in_view, t).r == 0u) return;
    vec4 value = imageLoad(u_lightmap, t);
    bool changed = value != imageLoad(u_streamed, t);
    imageStore(u_streamed, t, value);
    if (u_with_direction == 1) {
        vec4 u = imageLoad(u_direction, t);
        changed = changed || u != imageLoad(u_streamed_direction, t);
        imageStore(u_streamed_direction, t, u);
    }
    if (changed) atomicAdd(u_changed, 1u);
}
