// Cone tracing into the lightmap, one invocation per listed texel: RGB the
// diffuse irradiance / pi (u_parts bit 1: the cones plus the analytic light
// of the emissive surfaces, gi/area_light.glsl), A the specular luminance along the
// reflected view vector of u_camera_position (bit 2). With u_directional the
// specular part is view-independent and comes with the diffuse one:
// u_direction.xyz = the gradient of the incident luminance, relative to the
// luminance of RGB, which A repeats (docs/gi.md, directional specular; the
// stream does not carry A), and bit 2 is never asked for. Texels whose cones all
// start inside geometry are flagged as buried (behind a wall or under an
// object) so dilation replaces them.
#include "common/brdf.glsl"
#include "common/indirect.glsl"
#include "gi/cone_trace.glsl"
#include "gi/area_light.glsl"

layout(local_size_x = 64) in;

#define LC_TEXEL_LIST_ACCESS readonly
#include "gi/texel_list.glsl"

layout(binding = 5) uniform sampler2D u_tsg_position;
layout(binding = 6) uniform sampler2D u_tsg_normal;
layout(binding = 8) uniform sampler2D u_tsg_material;
layout(rgba16f, binding = 0) uniform image2D u_lightmap;
layout(r8, binding = 1) uniform writeonly image2D u_buried;
layout(r8ui, binding = 2) uniform writeonly uimage2D u_stale;   // cleared where diffuse is computed
layout(rgba16f, binding = 3) uniform writeonly image2D u_direction;   // u_directional only

uniform int u_directional;
uniform int u_parts;   // which parts this dispatch computes (each entry says which it needs)
uniform vec3 u_camera_position;

void main() {
    uint index = gl_GlobalInvocationID.x;
    if (index >= u_count) return;
    uint entry = u_texels[index];
    ivec2 t = lc_texel_of(entry);
    int parts = int(lc_parts_of(entry)) & u_parts;
    if (parts == 0) return;
    vec3 p = texelFetch(u_tsg_position, t, 0).xyz;
    vec3 n = normalize(texelFetch(u_tsg_normal, t, 0).xyz);
    vec4 value = imageLoad(u_lightmap, t);
    if ((parts & 1) != 0) {
        float buried;
        vec4 directional;
        value.rgb = lc_trace_diffuse_directional(p, n, buried, directional) + lc_area_irradiance(p, n) / LC_PI;
        if (u_directional == 1) {
            value.a = lc_luminance(value.rgb);
            vec3 u = any(isnan(directional.xyz)) ? vec3(0.0) : clamp(directional.xyz, vec3(-LC_DIRECTION_RANGE), vec3(LC_DIRECTION_RANGE));
            imageStore(u_direction, t, vec4(u, 1.0));
        }
        imageStore(u_buried, t, vec4(buried > 0.9 ? 1.0 : 0.0));
        imageStore(u_stale, t, uvec4(0u));
    }
    if ((parts & 2) != 0) {
        float roughness = texelFetch(u_tsg_material, t, 0).r;
        value.a = lc_trace_specular(p, n, normalize(u_camera_position - p), roughness);
    }
    // Saturate rather than overflow RGBA16F (and never store NaN).
    if (any(isnan(value))) value = vec4(0.0);
    value = clamp(value, vec4(0.0), vec4(65000.0));
    imageStore(u_lightmap, t, value);
}
