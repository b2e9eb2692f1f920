#include "gi/area_light_set.h"

#include "engine/log.h"

#include <algorithm>
#include <cmath>

namespace lc {
namespace {

// Mirrors struct LcAreaLight in shaders/gi/area_light.glsl (std430).
struct GpuAreaLight {
    glm::vec4 normal_first;     // xyz emitting normal, w first vertex index
    glm::vec4 radiance_count;   // rgb emitted radiance, w vertex count (3 per triangle)
    glm::vec4 shadow_origin;    // xyz shadow cube centre, w cube layer (-1: no shadow)
    glm::vec4 shadow_params;    // x far plane, y texel size per unit distance
};

struct GpuAreaLightHeader {
    glm::ivec4 count;
    GpuAreaLight lights[kMaxAreaLights];
};

constexpr GLsizeiptr kBlockBytes = sizeof(GpuAreaLightHeader) + sizeof(glm::vec4) * 3 * kMaxAreaLightTriangles;

}  // namespace

AreaLightSet::AreaLightSet(const Scene& scene, int max_lights, int shadow_resolution)
    : extraction_(extract_area_lights(scene, max_lights)),
      lift_scale_(std::max(scene.bounds().radius(), 1e-6f) * 1e-4f),
      shadows_(shadow_resolution),
      block_(Buffer::create()) {
    glNamedBufferStorage(block_.id(), kBlockBytes, nullptr, GL_DYNAMIC_STORAGE_BIT);
    const GpuAreaLightHeader empty{};
    glNamedBufferSubData(block_.id(), 0, sizeof(empty), &empty);
    const AreaLightExtraction& e = extraction_;
    if (e.emissive_materials > 0 && max_lights == 0)
        log_info("area lights: none (--area-lights 0): emission reaches other surfaces through the voxel cones only");
    else if (e.emissive_materials > 0)
        log_info("area lights: ", count(), " from ", e.emissive_materials - e.skipped_materials, " of ",
                 e.emissive_materials, " emissive materials",
                 e.skipped_materials ? " (the rest, over the light or triangle budget, stay voxel emission)" : "");
}

glm::vec3 AreaLightSet::shadow_origin(int i) const {
    const AreaLight& l = extraction_.lights[i];
    // In front of the emitter, so its own surface does not shadow it: 1 % of
    // its size plus a small fraction of the scene.
    return l.centre + l.normal * (0.01f * std::sqrt(l.area) + lift_scale_);
}

void AreaLightSet::update(const GpuScene& scene, StageTimer* timer) {
    if (count() == 0) return;
    StageScope stage(timer, "area_lights");
    std::vector<Light> virtual_lights;
    for (int i = 0; i < count(); ++i) {
        Light v;
        v.type = LightType::Point;
        v.position = shadow_origin(i);
        virtual_lights.push_back(v);
    }
    shadows_.run(scene, virtual_lights);

    GpuAreaLightHeader header{};
    header.count = glm::ivec4(count(), 0, 0, 0);
    std::vector<glm::vec4> vertices;
    for (int i = 0; i < count(); ++i) {
        const AreaLight& l = extraction_.lights[i];
        const ShadowInfo& s = shadows_.info()[i];
        GpuAreaLight& g = header.lights[i];
        g.normal_first = glm::vec4(l.normal, static_cast<float>(vertices.size()));
        g.radiance_count = glm::vec4(l.radiance, static_cast<float>(l.triangles.size()));
        g.shadow_origin = glm::vec4(shadow_origin(i), static_cast<float>(s.layer));
        g.shadow_params = glm::vec4(s.far_plane, s.texel, 0.0f, 0.0f);
        for (const glm::vec3& p : l.triangles) vertices.emplace_back(p, 1.0f);
    }
    glNamedBufferSubData(block_.id(), 0, sizeof(header), &header);
    glNamedBufferSubData(block_.id(), sizeof(header), static_cast<GLsizeiptr>(vertices.size() * sizeof(glm::vec4)),
                         vertices.data());
}

void AreaLightSet::bind() const {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kAreaLightBinding, block_.id());
    glBindTextureUnit(kAreaShadowUnit, shadows_.texture_cube_array());
}

}  // namespace lc
