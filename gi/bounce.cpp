#include "gi/bounce.h"

#include <algorithm>
#include <cstring>

namespace lc {

BounceSplat::BounceSplat(const VoxelGrid& grid)
    : grid_(grid),
      splat_({{GL_COMPUTE_SHADER, "bounce_splat.comp"}}),
      resolve_({{GL_COMPUTE_SHADER, "bounce_resolve.comp"}}),
      accum_(Buffer::create()),
      reduction_(Buffer::create()),
      volume_(Texture::create(GL_TEXTURE_3D)) {
    const GLsizeiptr voxels = static_cast<GLsizeiptr>(grid.resolution) * grid.resolution * grid.resolution;
    glNamedBufferStorage(accum_.id(), voxels * 8 * sizeof(GLuint), nullptr, GL_DYNAMIC_STORAGE_BIT);
    glNamedBufferStorage(reduction_.id(), 2 * sizeof(GLuint), nullptr, GL_DYNAMIC_STORAGE_BIT);
    glTextureStorage3D(volume_.id(), 1, GL_RGBA16F, grid.resolution, grid.resolution, 2 * grid.resolution);
    glTextureParameteri(volume_.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(volume_.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

float BounceSplat::prepare(const TexelGBuffer& tsg, const ConeTracer& tracer, GLuint side_axes, GLuint lightmap,
                          GLuint previous_lightmap, float tail_scale) {
    const GLuint zero[2] = {0, 0};
    glNamedBufferSubData(reduction_.id(), 0, sizeof(zero), zero);
    splat_.use();
    splat_.set("u_grid_origin", grid_.origin);
    splat_.set("u_voxel_size", grid_.voxel_size());
    splat_.set("u_voxel_resolution", grid_.resolution);
    splat_.set("u_tail_scale", previous_lightmap ? tail_scale : 0.0f);
    tsg.bind();
    glBindTextureUnit(3, lightmap);
    glBindTextureUnit(9, previous_lightmap ? previous_lightmap : lightmap);
    glBindTextureUnit(11, side_axes);
    glBindTextureUnit(4, tracer.buried());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, tracer.texel_list());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, accum_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, reduction_.id());
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, tracer.texel_list());

    // The largest value sets the fixed-point scale, so HDR scenes neither
    // overflow (up to 4096 texels per voxel) nor lose dim light.
    splat_.set("u_pass", 0);
    glDispatchComputeIndirect(0);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    GLuint bits = 0;
    glGetNamedBufferSubData(reduction_.id(), 0, sizeof(bits), &bits);
    float max_value = 0.0f;
    std::memcpy(&max_value, &bits, sizeof(max_value));
    return max_value > 0.0f ? 4.0e9f / (4096.0f * max_value) : 1.0f;
}

double BounceSplat::reflected_luminance(const TexelGBuffer& tsg, const ConeTracer& tracer, GLuint lightmap,
                                        StageTimer* timer) {
    StageScope stage(timer, "bounce");
    const std::size_t texels = std::max<std::size_t>(tracer.listed().texels, 1);
    // No texel exceeds the largest value: at this scale the sum fits 32 bits.
    const float scale = prepare(tsg, tracer, 0, lightmap, 0, 0.0f) * 4096.0f / static_cast<float>(texels);
    splat_.set("u_pass", 1);
    splat_.set("u_scale", scale);
    glDispatchComputeIndirect(0);
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
    GLuint sum = 0;
    glGetNamedBufferSubData(reduction_.id(), sizeof(GLuint), sizeof(sum), &sum);
    return double(sum) / double(scale);
}

void BounceSplat::run(const TexelGBuffer& tsg, const ConeTracer& tracer, const Voxelizer& voxels, GLuint lightmap,
                      StageTimer* timer, GLuint previous_lightmap, float tail_scale) {
    StageScope stage(timer, "bounce");
    const GLuint zero = 0;
    glClearNamedBufferData(accum_.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    const float scale = prepare(tsg, tracer, voxels.normal(), lightmap, previous_lightmap, tail_scale);
    splat_.set("u_pass", 2);
    splat_.set("u_scale", scale);
    glDispatchComputeIndirect(0);
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);

    resolve_.use();
    resolve_.set("u_voxel_resolution", grid_.resolution);
    resolve_.set("u_scale", scale);
    glBindImageTexture(0, volume_.id(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
    const GLuint groups = (grid_.resolution + 3) / 4;
    glDispatchCompute(groups, groups, groups);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);
}

}  // namespace lc
