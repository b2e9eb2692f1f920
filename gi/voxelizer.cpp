#include "gi/voxelizer.h"

#include "engine/gl_state.h"

#include <algorithm>
#include <vector>

namespace lc {
namespace {

Texture make_volume(GLenum format, int resolution) {
    Texture t = Texture::create(GL_TEXTURE_3D);
    glTextureStorage3D(t.id(), 1, format, resolution, resolution, resolution);
    glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return t;
}

// Levels 1.. of the grid (level 0 here is the grid's level 1), filtered as
// the anisotropic radiance mips are (gi/light_injection.cpp), empty outside.
// A float format: its filter weighs in float, as the RGBA16F mips' does, so a
// small weight that the mips still count never rounds to 0 here (an 8-bit
// unorm may be filtered in fixed point).
Texture make_occupancy_volume(const VoxelGrid& grid) {
    Texture t = Texture::create(GL_TEXTURE_3D);
    const int size = std::max(grid.resolution / 2, 1);
    const int levels = std::max(grid.levels() - 1, 1);
    glTextureStorage3D(t.id(), levels, GL_R16F, size, size, size);
    glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, levels > 1 ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
    glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(t.id(), GL_TEXTURE_MAX_LEVEL, levels - 1);
    const float empty[4] = {0, 0, 0, 0};
    for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTextureParameteri(t.id(), wrap, GL_CLAMP_TO_BORDER);
    glTextureParameterfv(t.id(), GL_TEXTURE_BORDER_COLOR, empty);
    return t;
}

constexpr GLuint kAccumStride = 13;   // shaders/gi/voxel_accum.glsl

}  // namespace

Voxelizer::Voxelizer(const VoxelGrid& grid)
    : grid_(grid),
      raster_({{GL_VERTEX_SHADER, "voxelize.vert"}, {GL_GEOMETRY_SHADER, "voxelize.geom"},
               {GL_FRAGMENT_SHADER, "voxelize.frag"}}),
      resolve_({{GL_COMPUTE_SHADER, "voxel_resolve.comp"}}),
      occupancy_program_({{GL_COMPUTE_SHADER, "voxel_occupancy.comp"}}),
      fbo_(Framebuffer::create()),
      accum_(Buffer::create()),
      albedo_opacity_(make_volume(GL_RGBA8, grid.resolution)),
      normal_(make_volume(GL_RGBA16F, grid.resolution)),
      emission_(make_volume(GL_RGBA16F, grid.resolution)),
      occupancy_(make_occupancy_volume(grid)) {
    const GLsizeiptr voxels = static_cast<GLsizeiptr>(grid.resolution) * grid.resolution * grid.resolution;
    glNamedBufferStorage(accum_.id(), voxels * kAccumStride * sizeof(GLuint), nullptr, GL_DYNAMIC_STORAGE_BIT);
    glNamedFramebufferParameteri(fbo_.id(), GL_FRAMEBUFFER_DEFAULT_WIDTH, grid.resolution);
    glNamedFramebufferParameteri(fbo_.id(), GL_FRAMEBUFFER_DEFAULT_HEIGHT, grid.resolution);
}

void Voxelizer::run(const GpuScene& scene, StageTimer* timer, const std::vector<std::uint8_t>& analytic_emitters) {
    StageScope stage(timer, "voxelize");
    ScopedGlState saved;
    const GLuint zero = 0;
    glClearNamedBufferData(accum_.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, accum_.id());

    glBindFramebuffer(GL_FRAMEBUFFER, fbo_.id());
    glViewport(0, 0, grid_.resolution, grid_.resolution);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    raster_.use();
    raster_.set("u_grid_origin", grid_.origin);
    raster_.set("u_voxel_size", grid_.voxel_size());
    raster_.set("u_voxel_resolution", grid_.resolution);
    scene.bind();
    const Scene& s = scene.scene();
    for (const GpuDraw& d : scene.draws()) {
        scene.bind_material(raster_, s.materials[d.material]);
        const auto m = static_cast<std::size_t>(d.material);
        if (m < analytic_emitters.size() && analytic_emitters[m]) raster_.set("u_emission", glm::vec3(0.0f));
        scene.draw(d);
    }
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);

    resolve_.use();
    resolve_.set("u_voxel_resolution", grid_.resolution);
    glBindImageTexture(0, albedo_opacity_.id(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA8);
    glBindImageTexture(1, normal_.id(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
    glBindImageTexture(2, emission_.id(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
    const GLuint groups = (grid_.resolution + 3) / 4;
    glDispatchCompute(groups, groups, groups);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    build_occupancy();
}

void Voxelizer::build_occupancy() {
    occupancy_program_.use();
    glBindTextureUnit(10, albedo_opacity_.id());
    glBindTextureUnit(11, occupancy_.id());
    const int levels = std::max(grid_.levels() - 1, 1);
    for (int level = 0; level < levels; ++level) {
        const int size = std::max(grid_.resolution >> (level + 1), 1);
        occupancy_program_.set("u_level", level);
        occupancy_program_.set("u_size", size);
        glBindImageTexture(0, occupancy_.id(), level, GL_TRUE, 0, GL_WRITE_ONLY, GL_R16F);
        const GLuint groups = static_cast<GLuint>((size + 3) / 4);
        glDispatchCompute(groups, groups, groups);
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    }
}

std::size_t Voxelizer::count_filled() const {
    const std::size_t n = static_cast<std::size_t>(grid_.resolution) * grid_.resolution * grid_.resolution;
    std::vector<std::uint8_t> data(n * 4);
    glGetTextureImage(albedo_opacity_.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, static_cast<GLsizei>(data.size()), data.data());
    std::size_t filled = 0;
    for (std::size_t i = 3; i < data.size(); i += 4) filled += data[i] > 0;
    return filled;
}

}  // namespace lc
