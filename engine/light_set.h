// The scene's lights on the GPU: the std140 light block (binding 0, mirrors
// LcLight in shaders/common/punctual_light.glsl) and the shadow maps (texture
// units 1 and 2, see shaders/shadow_lookup.glsl). Shared by every pass that
// evaluates direct light: the forward renderer and the GI light injection.
#pragma once

#include "engine/gl_objects.h"
#include "engine/shadow_maps.h"

#include <vector>

namespace lc {

constexpr int kMaxLights = 16;
constexpr GLuint kLightBlockBinding = 0;
constexpr GLuint kShadow2dUnit = 1, kShadowCubeUnit = 2;

class LightSet {
public:
    explicit LightSet(int shadow_resolution = 1024);

    // Renders the shadow maps and fills the light block; call when lights or
    // geometry change. Lights past kMaxLights are ignored with a warning.
    void update(const GpuScene& scene, const std::vector<Light>& lights);

    // Binds the light block and the shadow maps for a pass that shades.
    void bind() const;

    int count() const { return count_; }
    const std::vector<Light>& lights() const { return lights_; }
    // The "#define" a shader needs to size its light array.
    static std::string max_lights_define();

private:
    ShadowMaps shadows_;
    Buffer block_;
    std::vector<Light> lights_;
    int count_ = 0;
};

}  // namespace lc
