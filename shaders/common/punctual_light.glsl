// KHR_lights_punctual lights as every lightcast renderer evaluates them.
// Units: directional intensity in lux (lm/m^2), point and spot in candela
// (lm/sr); colour is linear RGB. The incident "irradiance at normal incidence"
// of a point or spot light at distance d is intensity / d^2, windowed by range.
#ifndef LC_PUNCTUAL_LIGHT_GLSL
#define LC_PUNCTUAL_LIGHT_GLSL

const int LC_LIGHT_DIRECTIONAL = 0;
const int LC_LIGHT_POINT = 1;
const int LC_LIGHT_SPOT = 2;

// std140 layout; the C++ side mirrors it (engine/light_buffer.h).
struct LcLight {
    vec4 position_type;     // xyz world position, w type (LC_LIGHT_*)
    vec4 direction_range;   // xyz unit direction the light travels, w range (0 = infinite)
    vec4 color_intensity;   // rgb linear colour, a intensity
    vec4 spot_shadow;       // x spot scale, y spot offset, z shadow layer (-1: none), w shadow far plane
    vec4 shadow_texel;      // x shadow texel size (world units at distance 1, or absolute for directional)
    mat4 shadow_matrix;     // world -> shadow clip space (directional and spot)
};

struct LcLightSample {
    vec3 l;          // unit vector from the surface towards the light
    vec3 radiance;   // incident irradiance at normal incidence (colour * intensity * attenuation)
    float distance;  // to the light (huge for directional)
};

LcLightSample lc_sample_light(LcLight light, vec3 world) {
    LcLightSample s;
    int type = int(light.position_type.w + 0.5);
    vec3 color = light.color_intensity.rgb * light.color_intensity.a;
    if (type == LC_LIGHT_DIRECTIONAL) {
        s.l = -light.direction_range.xyz;
        s.radiance = color;
        s.distance = 1e30;
        return s;
    }
    vec3 to_light = light.position_type.xyz - world;
    float d2 = max(dot(to_light, to_light), 1e-12);
    float d = sqrt(d2);
    s.l = to_light / d;
    s.distance = d;
    float attenuation = 1.0 / d2;
    float range = light.direction_range.w;
    if (range > 0.0) {
        float r = d / range;
        attenuation *= clamp(1.0 - r * r * r * r, 0.0, 1.0);
    }
    if (type == LC_LIGHT_SPOT) {
        float cd = dot(light.direction_range.xyz, -s.l);
        float spot = clamp(cd * light.spot_shadow.x + light.spot_shadow.y, 0.0, 1.0);
        attenuation *= spot * spot;
    }
    s.radiance = color * attenuation;
    return s;
}

#endif
