#include "apps/studio/texture_views.h"

#include "gi/lightmap_refiner.h"

#include "engine/gl_state.h"
#include "gi/texel_gbuffer.h"

#include <algorithm>

namespace lc {
namespace {

GLuint groups(int n) { return static_cast<GLuint>((n + 7) / 8); }

// Unbinds what a view pass bound, so no texture or image stays attached to
// the units it used (ScopedGlState restores the program and the rest).
void unbind_units(int textures, int images) {
    for (int i = 0; i < textures; ++i) glBindTextureUnit(i, 0);
    for (int i = 0; i < images; ++i) glBindImageTexture(i, 0, 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA8);
}

void finish_pass() {
    // ImGui samples the result later in this frame.
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT |
                    GL_FRAMEBUFFER_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
}

}  // namespace

bool ViewTexture::ensure(int width, int height) {
    width = std::max(width, 1);
    height = std::max(height, 1);
    if (texture_ && width == width_ && height == height_) return false;
    texture_ = Texture::create(GL_TEXTURE_2D);
    glTextureStorage2D(texture_.id(), 1, GL_RGBA8, width, height);
    glTextureParameteri(texture_.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(texture_.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTextureParameteri(texture_.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(texture_.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    width_ = width;
    height_ = height;
    return true;
}

MarkmapView::MarkmapView()
    : program_({{GL_COMPUTE_SHADER, "studio_markmap.comp"}}), counts_(Buffer::create()) {
    glNamedBufferStorage(counts_.id(), 4 * sizeof(GLuint), nullptr, GL_DYNAMIC_STORAGE_BIT);
}

MarkCounts MarkmapView::run(GLuint markmap, GLuint tsg_position, int resolution) {
    ScopedGlState saved;
    out_.ensure(resolution, resolution);
    const GLuint zero[4] = {0, 0, 0, 0};
    glNamedBufferSubData(counts_.id(), 0, sizeof(zero), zero);
    program_.use();
    program_.set("u_resolution", resolution);
    glBindImageTexture(0, markmap, 0, GL_FALSE, 0, GL_READ_ONLY, GL_R8UI);
    glBindImageTexture(1, out_.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA8);
    glBindTextureUnit(0, tsg_position);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, counts_.id());
    glDispatchCompute(groups(resolution), groups(resolution), 1);
    finish_pass();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, 0);
    unbind_units(1, 2);
    GLuint counts[4] = {};
    glGetNamedBufferSubData(counts_.id(), 0, sizeof(counts), counts);
    return {counts[0], counts[1], counts[2], counts[3]};
}

TsgView::TsgView() : program_({{GL_COMPUTE_SHADER, "studio_tsg_view.comp"}}) {}

void TsgView::run(const TexelGBuffer& tsg, TsgChannel channel, const Bounds& bounds) {
    ScopedGlState saved;
    const int n = tsg.resolution();
    out_.ensure(n, n);
    program_.use();
    program_.set("u_resolution", n);
    program_.set("u_mode", static_cast<int>(channel));
    program_.set("u_bounds_min", bounds.min);
    program_.set("u_bounds_max", bounds.max);
    glBindTextureUnit(0, tsg.position());
    glBindTextureUnit(1, tsg.normal());
    glBindTextureUnit(2, tsg.albedo());
    glBindTextureUnit(3, tsg.material());
    glBindImageTexture(0, out_.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA8);
    glDispatchCompute(groups(n), groups(n), 1);
    finish_pass();
    unbind_units(4, 1);
}

LightmapView::LightmapView() : program_({{GL_COMPUTE_SHADER, "studio_lightmap_view.comp"}}) {}

void LightmapView::run(GLuint lightmap, GLuint tsg_position, int resolution, bool alpha, float exposure_ev,
                       bool outline) {
    ScopedGlState saved;
    out_.ensure(resolution, resolution);
    program_.use();
    program_.set("u_resolution", resolution);
    program_.set("u_mode", alpha ? 1 : 0);
    program_.set("u_exposure", exposure_ev);
    program_.set("u_outline", outline ? 1 : 0);
    glBindTextureUnit(0, lightmap);
    glBindTextureUnit(1, tsg_position);
    glBindImageTexture(0, out_.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA8);
    glDispatchCompute(groups(resolution), groups(resolution), 1);
    finish_pass();
    unbind_units(2, 1);
}

RefineView::RefineView() : program_({{GL_COMPUTE_SHADER, "studio_refine_view.comp"}}) {}

void RefineView::run(const LightmapRefiner& refiner, int resolution, int mode) {
    ScopedGlState saved;
    out_.ensure(resolution, resolution);
    program_.use();
    program_.set("u_resolution", resolution);
    program_.set("u_mode", mode);
    program_.set("u_target", float(refiner.options().target_rel_se));
    program_.set("u_floor", float(refiner.luminance_floor()));
    program_.set("u_max_paths", float(std::max<std::uint64_t>(refiner.max_paths_per_texel(), 16)));
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 17, refiner.tracer().sums());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 18, refiner.tracer().moments());
    glBindImageTexture(1, refiner.tracer().texel_map(), 0, GL_FALSE, 0, GL_READ_ONLY, GL_R32I);
    glBindImageTexture(0, out_.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA8);
    glDispatchCompute(groups(resolution), groups(resolution), 1);
    finish_pass();
}

VoxelSliceView::VoxelSliceView() : program_({{GL_COMPUTE_SHADER, "studio_voxel_slice.comp"}}) {}

void VoxelSliceView::run(GLuint albedo, const RadianceVolume& radiance, int resolution, const VoxelSlice& s) {
    ScopedGlState saved;
    const bool is_albedo = s.channel == VoxelChannel::Albedo;
    const int level = is_albedo ? 0 : std::max(s.level, 0);
    const int size = std::max(resolution >> level, 1);
    out_.ensure(size, size);
    program_.use();
    program_.set("u_size", size);
    program_.set("u_level", level);
    program_.set("u_mode", s.channel == VoxelChannel::Opacity ? 1 : 0);
    program_.set("u_srgb", is_albedo ? 1 : 0);
    program_.set("u_axis", std::clamp(s.axis, 0, 2));
    program_.set("u_slice", std::clamp(s.slice, 0, size - 1));
    program_.set("u_exposure", s.exposure_ev);
    glBindTextureUnit(0, is_albedo ? albedo : radiance.base);
    for (int axis = 0; axis < 3; ++axis) glBindTextureUnit(1 + axis, radiance.aniso_pairs[axis]);
    program_.set("u_negative_offset", level > 0 ? radiance.layout.negative_offset() >> (level - 1) : 0);
    glBindImageTexture(0, out_.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA8);
    glDispatchCompute(groups(size), groups(size), 1);
    finish_pass();
    unbind_units(4, 1);
}

DisplayPass::DisplayPass() : program_({{GL_COMPUTE_SHADER, "studio_display.comp"}}) {}

void DisplayPass::run(GLuint hdr, int width, int height, float exposure_ev) {
    ScopedGlState saved;
    out_.ensure(width, height);
    program_.use();
    glProgramUniform2i(program_.id(), program_.location("u_size"), width, height);
    program_.set("u_exposure", exposure_ev);
    glBindTextureUnit(0, hdr);
    glBindImageTexture(0, out_.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA8);
    glDispatchCompute(groups(width), groups(height), 1);
    finish_pass();
    unbind_units(1, 1);
}

}  // namespace lc
