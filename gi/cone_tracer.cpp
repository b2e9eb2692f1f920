#include "gi/cone_tracer.h"

#include <glm/matrix.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lc {

std::vector<glm::vec4> diffuse_cone_set(int count) {
    if (count < 1 || count > 32) throw std::invalid_argument("diffuse cone count must be in [1, 32]");
    std::vector<glm::vec4> cones;
    const float golden = 2.39996323f;   // pi * (3 - sqrt 5)
    const float weight = 2.0f * 3.14159265f / count;
    for (int i = 0; i < count; ++i) {
        // Equal-area rings of the hemisphere: cos(theta) uniform in (0, 1].
        const float z = 1.0f - (i + 0.5f) / count;
        const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
        const float phi = golden * i;
        cones.emplace_back(r * std::cos(phi), r * std::sin(phi), z, weight);
    }
    return cones;
}

float diffuse_cone_tan(const ConeOptions& o) {
    if (o.aperture_deg > 0.0f) return std::tan(glm::radians(std::min(o.aperture_deg, 179.0f)) * 0.5f);
    // Half-angle whose cap covers 1/count of the hemisphere: 1 - cos = 1/count.
    const float cos_half = 1.0f - 1.0f / o.diffuse_cones;
    return std::tan(std::acos(std::max(cos_half, -1.0f)));
}

const char* to_string(SpecularMode mode) { return mode == SpecularMode::Directional ? "directional" : "view"; }

SpecularMode parse_specular_mode(const std::string& text) {
    if (text == "view") return SpecularMode::View;
    if (text == "directional") return SpecularMode::Directional;
    throw std::invalid_argument("specular mode '" + text + "': expected view or directional");
}

glm::mat3 directional_fit_matrix(const std::vector<glm::vec4>& cones) {
    // The scatter of the cone directions around their mean (solid-angle
    // weights, normalised), inverted; the small ridge keeps a one- or
    // two-cone set invertible and gives its unmeasured components no gradient.
    glm::vec3 mean(0.0f);
    float total = 0.0f;
    for (const glm::vec4& c : cones) {
        mean += c.w * glm::vec3(c);
        total += c.w;
    }
    mean /= std::max(total, 1e-8f);
    glm::mat3 scatter(0.0f);
    for (const glm::vec4& c : cones) {
        const glm::vec3 x = glm::vec3(c) - mean;
        scatter += c.w * glm::outerProduct(x, x);
    }
    scatter /= std::max(total, 1e-8f);
    return glm::inverse(scatter + glm::mat3(1e-3f));
}

void set_cone_uniforms(const Program& program, const VoxelGrid& grid, const ConeOptions& options,
                       const RadianceVolume& radiance) {
    program.set("u_grid_origin", grid.origin);
    program.set("u_grid_size", grid.size);
    program.set("u_voxel_size", grid.voxel_size());
    program.set("u_max_lod", static_cast<float>(grid.levels() - 1));
    program.set("u_step", options.step);
    program.set("u_skip_empty", options.skip_empty ? 1 : 0);
    program.set("u_normal_offset", options.normal_offset);
    const std::vector<glm::vec4> cones = diffuse_cone_set(options.diffuse_cones);
    program.set("u_cone_count", static_cast<int>(cones.size()));
    program.set("u_cone_tan", diffuse_cone_tan(options));
    glProgramUniform4fv(program.id(), program.location("u_cones"), static_cast<GLsizei>(cones.size()), &cones[0][0]);
    const glm::mat3 fit = directional_fit_matrix(cones);
    glProgramUniformMatrix3fv(program.id(), program.location("u_l1_fit"), 1, GL_FALSE, &fit[0][0]);
    glBindTextureUnit(4, radiance.base);
    glBindTextureUnit(22, radiance.base_back);
    glBindTextureUnit(23, radiance.side_axis);
    glBindTextureUnit(19, radiance.occupancy);
    for (int axis = 0; axis < 3; ++axis) glBindTextureUnit(14 + axis, radiance.aniso_pairs[axis]);
    program.set("u_aniso_half", radiance.layout.half);
    program.set("u_aniso_gap", radiance.layout.gap);
}

namespace {
constexpr GLuint kListHeaderWords = 8;   // shaders/gi/texel_list.glsl
}  // namespace

ConeTracer::ConeTracer(int resolution, const VoxelGrid& grid)
    : grid_(grid),
      trace_program_({{GL_COMPUTE_SHADER, "cone_trace_lightmap.comp"}}),
      list_(Buffer::create()),
      buried_(Texture::create(GL_TEXTURE_2D)) {
    const GLsizeiptr bytes = (kListHeaderWords + static_cast<GLsizeiptr>(resolution) * resolution) * sizeof(GLuint);
    glNamedBufferStorage(list_.id(), bytes, nullptr, GL_DYNAMIC_STORAGE_BIT);
    glTextureStorage2D(buried_.id(), 1, GL_R8, resolution, resolution);
    const float zero[4] = {0, 0, 0, 0};
    glClearTexImage(buried_.id(), 0, GL_RED, GL_FLOAT, zero);
}

void ConeTracer::clear_list() {
    const GLuint header[kListHeaderWords] = {0, 1, 1, 0, 0, 0, 0, 0};   // dispatch x, y, z; counts
    glNamedBufferSubData(list_.id(), 0, sizeof(header), header);
}

ConeTracer::Counts ConeTracer::listed() const {
    GLuint header[kListHeaderWords] = {};
    glGetNamedBufferSubData(list_.id(), 0, sizeof(header), header);
    return {header[3], header[4], header[5]};
}

void ConeTracer::run(const TexelGBuffer& tsg, const RadianceVolume& radiance, const AreaLightSet& area_lights,
                     GLuint lightmap, GLuint stale, int parts, const glm::vec3& camera_position,
                     const ConeOptions& options, StageTimer* timer, const char* stage_name, GLuint direction) {
    StageScope stage(timer, stage_name);
    trace_program_.use();
    set_cone_uniforms(trace_program_, grid_, options, radiance);
    trace_program_.set("u_parts", parts);
    trace_program_.set("u_camera_position", camera_position);
    trace_program_.set("u_directional", direction ? 1 : 0);
    tsg.bind();
    area_lights.bind();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, list_.id());
    glBindImageTexture(0, lightmap, 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA16F);
    glBindImageTexture(1, buried_.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_R8);
    glBindImageTexture(2, stale, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_R8UI);
    if (direction) glBindImageTexture(3, direction, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA16F);
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, list_.id());
    glDispatchComputeIndirect(0);
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
}

}  // namespace lc
