#include "engine/light_set.h"

#include "engine/log.h"

#include <cmath>

namespace lc {
namespace {

// Mirrors struct LcLight in shaders/common/punctual_light.glsl (std140).
struct GpuLight {
    glm::vec4 position_type;
    glm::vec4 direction_range;
    glm::vec4 color_intensity;
    glm::vec4 spot_shadow;
    glm::vec4 shadow_texel;
    glm::mat4 shadow_matrix;
};
static_assert(sizeof(GpuLight) == 144, "std140 layout of LcLight");

struct GpuLightBlock {
    glm::ivec4 count;
    GpuLight lights[kMaxLights];
};

float light_type_code(LightType t) {
    switch (t) {
        case LightType::Directional: return 0.0f;
        case LightType::Point: return 1.0f;
        case LightType::Spot: return 2.0f;
    }
    return 1.0f;
}

}  // namespace

LightSet::LightSet(int shadow_resolution) : shadows_(shadow_resolution), block_(Buffer::create()) {
    glNamedBufferStorage(block_.id(), sizeof(GpuLightBlock), nullptr, GL_DYNAMIC_STORAGE_BIT);
    const GpuLightBlock empty{};
    glNamedBufferSubData(block_.id(), 0, sizeof(empty), &empty);
}

std::string LightSet::max_lights_define() { return "LC_MAX_LIGHTS " + std::to_string(kMaxLights); }

void LightSet::update(const GpuScene& scene, const std::vector<Light>& all) {
    lights_.assign(all.begin(), all.begin() + std::min<std::size_t>(all.size(), kMaxLights));
    if (all.size() > lights_.size()) log_warn("only the first ", kMaxLights, " of ", all.size(), " lights are used");
    shadows_.run(scene, lights_);
    GpuLightBlock block{};
    block.count = glm::ivec4(static_cast<int>(lights_.size()), 0, 0, 0);
    for (std::size_t i = 0; i < lights_.size(); ++i) {
        const Light& l = lights_[i];
        const ShadowInfo& s = shadows_.info()[i];
        GpuLight& g = block.lights[i];
        g.position_type = glm::vec4(l.position, light_type_code(l.type));
        g.direction_range = glm::vec4(glm::normalize(l.direction), l.range);
        g.color_intensity = glm::vec4(l.color, l.intensity);
        // KHR_lights_punctual's smooth cone: clamp(cd * scale + offset, 0, 1)^2.
        const float cos_outer = std::cos(l.outer_cone), cos_inner = std::cos(l.inner_cone);
        const float scale = 1.0f / std::max(1e-3f, cos_inner - cos_outer);
        g.spot_shadow = glm::vec4(scale, -cos_outer * scale, static_cast<float>(s.layer), s.far_plane);
        g.shadow_texel = glm::vec4(s.texel, 0.0f, 0.0f, 0.0f);
        g.shadow_matrix = s.matrix;
    }
    glNamedBufferSubData(block_.id(), 0, sizeof(block), &block);
    count_ = static_cast<int>(lights_.size());
}

void LightSet::bind() const {
    glBindBufferBase(GL_UNIFORM_BUFFER, kLightBlockBinding, block_.id());
    glBindTextureUnit(kShadow2dUnit, shadows_.texture_2d_array());
    glBindTextureUnit(kShadowCubeUnit, shadows_.texture_cube_array());
}

}  // namespace lc
