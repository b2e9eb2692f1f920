// The scene's emissive surfaces as area lights on the GPU: their triangles
// and parameters in one storage block (binding kAreaLightBinding, mirrors
// shaders/gi/area_light.glsl) and one shadow cube per light, rendered from a
// virtual point light just in front of the emitter's centre (texture unit
// kAreaShadowUnit). Used by the lightmap trace, the light injection and the
// per-pixel screen-vct path, so all three add the same analytic term.
#pragma once

#include "engine/gl_objects.h"
#include "engine/gpu_scene.h"
#include "engine/shadow_maps.h"
#include "engine/stage_timer.h"
#include "gi/area_lights.h"

namespace lc {

constexpr GLuint kAreaLightBinding = 6;   // shader storage block
constexpr GLuint kAreaShadowUnit = 21;    // samplerCubeArrayShadow

class AreaLightSet {
public:
    // Extracts at most `max_lights` emitters from `scene` (0: none; their
    // emission then stays in the voxels as before).
    AreaLightSet(const Scene& scene, int max_lights, int shadow_resolution = 512);

    // Renders the shadow cubes and uploads the block; call when geometry changes.
    void update(const GpuScene& scene, StageTimer* timer = nullptr);
    // Binds the block and the shadow cubes for a pass that adds area light.
    void bind() const;

    int count() const { return static_cast<int>(extraction_.lights.size()); }
    const std::vector<AreaLight>& lights() const { return extraction_.lights; }
    // Per material: 1 where the emission is carried here, not by the voxels.
    const std::vector<std::uint8_t>& analytic_materials() const { return extraction_.analytic_materials; }
    const AreaLightExtraction& extraction() const { return extraction_; }
    // Where the shadow cube of light i sits: the centre, lifted along the normal.
    glm::vec3 shadow_origin(int i) const;

private:
    AreaLightExtraction extraction_;
    float lift_scale_;
    ShadowMaps shadows_;
    Buffer block_;
};

}  // namespace lc
