#include "gi/light_injection.h"

namespace lc {

LightInjection::LightInjection(const VoxelGrid& grid)
    : grid_(grid),
      program_({{GL_COMPUTE_SHADER, "inject_light.comp"}}, {LightSet::max_lights_define()}),
      radiance_(Texture::create(GL_TEXTURE_3D)),
      empty_bounce_(Texture::create(GL_TEXTURE_3D)) {
    const int r = grid.resolution;
    glTextureStorage3D(radiance_.id(), grid.levels(), GL_RGBA16F, r, r, r);
    glTextureParameteri(radiance_.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTextureParameteri(radiance_.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(radiance_.id(), GL_TEXTURE_MAX_LEVEL, grid.levels() - 1);
    for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTextureParameteri(radiance_.id(), wrap, GL_CLAMP_TO_BORDER);   // outside the volume: empty
    const float transparent[4] = {0, 0, 0, 0};
    glTextureParameterfv(radiance_.id(), GL_TEXTURE_BORDER_COLOR, transparent);
    glTextureStorage3D(empty_bounce_.id(), 1, GL_RGBA16F, 1, 1, 1);
    glClearTexImage(empty_bounce_.id(), 0, GL_RGBA, GL_FLOAT, transparent);
}

void LightInjection::run(const Voxelizer& voxels, const LightSet& lights, GLuint bounce, StageTimer* timer,
                         bool direct) {
    {
        StageScope stage(timer, "inject");
        program_.use();
        program_.set("u_grid_origin", grid_.origin);
        program_.set("u_voxel_size", grid_.voxel_size());
        program_.set("u_voxel_resolution", grid_.resolution);
        program_.set("u_direct", direct ? 1 : 0);
        lights.bind();
        glBindTextureUnit(10, voxels.albedo_opacity());
        glBindTextureUnit(11, voxels.normal());
        glBindTextureUnit(12, voxels.emission());
        glBindTextureUnit(13, bounce ? bounce : empty_bounce_.id());
        glBindImageTexture(0, radiance_.id(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
        const GLuint groups = (grid_.resolution + 3) / 4;
        glDispatchCompute(groups, groups, groups);
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    }
    StageScope stage(timer, "mipmap");
    // Box-filtered isotropic mips: premultiplied radiance and opacity average
    // together, which is what front-to-back cone accumulation needs.
    glGenerateTextureMipmap(radiance_.id());
}

}  // namespace lc
