#include "gi/light_injection.h"

#include <algorithm>

namespace lc {

AnisoLayout AnisoLayout::for_grid(const VoxelGrid& grid) {
    AnisoLayout layout;
    layout.half = std::max(grid.resolution / 2, 1);
    layout.levels = std::max(grid.levels() - 1, 1);
    // One texel at the coarsest mip level, which is 2^(levels - 1) smaller.
    layout.gap = 1 << (layout.levels - 1);
    return layout;
}

LightInjection::LightInjection(const VoxelGrid& grid)
    : grid_(grid),
      program_({{GL_COMPUTE_SHADER, "inject_light.comp"}}, {LightSet::max_lights_define()}),
      mip_program_({{GL_COMPUTE_SHADER, "aniso_mip.comp"}}),
      empty_area_lights_(Scene{}, 0, 1),
      radiance_(Texture::create(GL_TEXTURE_3D)),
      radiance_back_(Texture::create(GL_TEXTURE_3D)),
      empty_bounce_(Texture::create(GL_TEXTURE_3D)) {
    const int r = grid.resolution;
    const float transparent[4] = {0, 0, 0, 0};
    auto configure = [&](GLuint t, int levels) {
        glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, levels > 1 ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
        glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTextureParameteri(t, GL_TEXTURE_MAX_LEVEL, levels - 1);
        for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
            glTextureParameteri(t, wrap, GL_CLAMP_TO_BORDER);   // outside the volume: empty
        glTextureParameterfv(t, GL_TEXTURE_BORDER_COLOR, transparent);
    };
    glTextureStorage3D(radiance_.id(), 1, GL_RGBA16F, r, r, r);
    configure(radiance_.id(), 1);
    glTextureStorage3D(radiance_back_.id(), 1, GL_RGBA16F, r, r, r);
    configure(radiance_back_.id(), 1);
    layout_ = AnisoLayout::for_grid(grid);
    for (int axis = 0; axis < 3; ++axis) {
        Texture& t = aniso_pairs_[axis];
        t = Texture::create(GL_TEXTURE_3D);
        int extent[3] = {layout_.half, layout_.half, layout_.half};
        extent[axis] = layout_.width();
        glTextureStorage3D(t.id(), layout_.levels, GL_RGBA16F, extent[0], extent[1], extent[2]);
        configure(t.id(), layout_.levels);
        for (int level = 0; level < layout_.levels; ++level)   // the gaps stay empty
            glClearTexImage(t.id(), level, GL_RGBA, GL_FLOAT, transparent);
    }
    glTextureStorage3D(empty_bounce_.id(), 1, GL_RGBA16F, 1, 1, 1);
    glClearTexImage(empty_bounce_.id(), 0, GL_RGBA, GL_FLOAT, transparent);
}

void LightInjection::run(const Voxelizer& voxels, const LightSet& lights, const AreaLightSet* area_lights,
                         GLuint bounce, StageTimer* timer, bool direct) {
    {
        StageScope stage(timer, "inject");
        program_.use();
        program_.set("u_grid_origin", grid_.origin);
        program_.set("u_voxel_size", grid_.voxel_size());
        program_.set("u_voxel_resolution", grid_.resolution);
        program_.set("u_direct", direct ? 1 : 0);
        lights.bind();
        (area_lights ? *area_lights : empty_area_lights_).bind();   // the block must be bound even when unused
        glBindTextureUnit(10, voxels.albedo_opacity());
        glBindTextureUnit(11, voxels.normal());
        glBindTextureUnit(12, voxels.emission());
        glBindTextureUnit(13, bounce ? bounce : empty_bounce_.id());
        program_.set("u_has_bounce", bounce ? 1 : 0);
        glBindImageTexture(0, radiance_.id(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
        glBindImageTexture(1, radiance_back_.id(), 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
        side_axis_ = voxels.normal();
        occupancy_ = voxels.occupancy();
        const GLuint groups = (grid_.resolution + 3) / 4;
        glDispatchCompute(groups, groups, groups);
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    }
    StageScope stage(timer, "mipmap");
    build_mips();
}

void LightInjection::build_mips() {
    mip_program_.use();
    for (int level = 0; level < layout_.levels; ++level) {
        const int size = grid_.resolution >> (level + 1);
        // Level 1 of the volume is built from the isotropic base; each later
        // level from the same direction's previous one.
        for (int axis = 0; axis < 3; ++axis)
            glBindTextureUnit(10 + axis, level == 0 ? radiance_.id() : aniso_pairs_[axis].id());
        mip_program_.set("u_src_level", level == 0 ? 0 : level - 1);
        mip_program_.set("u_from_base", level == 0 ? 1 : 0);
        mip_program_.set("u_negative_offset", layout_.negative_offset() >> level);
        mip_program_.set("u_src_negative_offset", level == 0 ? 0 : layout_.negative_offset() >> (level - 1));
        glBindTextureUnit(16, radiance_back_.id());
        glBindTextureUnit(17, side_axis_);
        mip_program_.set("u_size", size);
        for (int axis = 0; axis < 3; ++axis)
            glBindImageTexture(axis, aniso_pairs_[axis].id(), level, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
        const GLuint groups = (size + 3) / 4;
        glDispatchCompute(groups, groups, groups);
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    }
}

RadianceVolume LightInjection::radiance() const {
    RadianceVolume v;
    v.base = radiance_.id();
    v.base_back = radiance_back_.id();
    v.side_axis = side_axis_;
    v.occupancy = occupancy_;
    for (int axis = 0; axis < 3; ++axis) v.aniso_pairs[axis] = aniso_pairs_[axis].id();
    v.layout = layout_;
    return v;
}

}  // namespace lc
