// Emissive surfaces as area lights (CPU side, no GL): the scene's emissive
// triangles grouped into a few one-sided planar emitters, and Lambert's
// closed-form irradiance of a polygon, which the GPU evaluates the same way
// (shaders/gi/area_light.glsl).
#pragma once

#include "engine/scene.h"

#include <cstdint>
#include <vector>

namespace lc {

constexpr int kMaxAreaLights = 16;          // shaders/gi/area_light.glsl: LC_MAX_AREA_LIGHTS
constexpr int kMaxAreaLightTriangles = 512; // bounds the per-texel cost (every texel visits every triangle)

// One connected, coplanar cluster of emissive triangles of one material,
// emitting from one side (a double-sided material gives two lights).
struct AreaLight {
    int material = 0;
    std::vector<glm::vec3> triangles;   // 3 corners per triangle, world space
    glm::vec3 normal{0.0f, -1.0f, 0.0f};   // unit; the side that emits
    glm::vec3 centre{0.0f};             // area-weighted centroid
    glm::vec3 radiance{0.0f};           // Material::emission()
    float area = 0.0f;
};

struct AreaLightExtraction {
    std::vector<AreaLight> lights;
    // Per Scene::materials entry: 1 when all of its emission is carried by
    // `lights` (the voxelizer then leaves its emission out, or the cones
    // would see it a second time).
    std::vector<std::uint8_t> analytic_materials;
    int emissive_materials = 0;   // materials with emission > 0 on some triangle
    int skipped_materials = 0;    // of those, left to the voxels (over the light or triangle budget)
};

// Groups the emissive triangles of `scene` into at most `max_lights` lights
// (<= kMaxAreaLights), brightest materials first; a material is handled
// analytically only as a whole. max_lights = 0 handles none.
AreaLightExtraction extract_area_lights(const Scene& scene, int max_lights);

// Irradiance at `p` (surface normal `n`) from a polygon of radiance `L`
// emitting towards `emitter_normal`, unoccluded. Lambert's formula for
// polygons, exact at any distance once the polygon is clipped to the
// receiver's upper hemisphere: E = L/2 * |sum_i angle_i * dot(n, unit(v_i x v_i+1))|.
glm::vec3 polygon_irradiance(const std::vector<glm::vec3>& polygon, const glm::vec3& emitter_normal,
                             const glm::vec3& L, const glm::vec3& p, const glm::vec3& n);
// The same summed over a light's triangles.
glm::vec3 area_light_irradiance(const AreaLight& light, const glm::vec3& p, const glm::vec3& n);

// True when some triangle's material emits (emission > 0).
bool scene_has_emission(const Scene& scene);

}  // namespace lc
