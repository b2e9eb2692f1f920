#include "gi/depth_pyramid.h"

#include <algorithm>

namespace lc {

DepthPyramid::DepthPyramid() : program_({{GL_COMPUTE_SHADER, "depth_pyramid.comp"}}) {}

void DepthPyramid::resize(int width, int height, int layers) {
    if (width == width_ && height == height_ && layers == layers_) return;
    width_ = width;
    height_ = height;
    layers_ = layers;
    level_count_ = 0;
    for (int w = width / 2, h = height / 2; w >= 1 || h >= 1; w /= 2, h /= 2) ++level_count_;
    levels_ = Texture::create(GL_TEXTURE_2D_ARRAY);
    if (level_count_ == 0) return;   // a 1x1 map: its pixel is its own farthest depth
    glTextureStorage3D(levels_.id(), level_count_, GL_R32F, std::max(1, width / 2), std::max(1, height / 2), layers);
}

void DepthPyramid::build(GLuint depth_maps, int layer) {
    program_.use();
    program_.set("u_layer", layer);
    glBindTextureUnit(20, depth_maps);
    int src_w = width_, src_h = height_;
    for (int k = 1; k <= level_count_; ++k) {
        const int w = std::max(1, width_ >> k), h = std::max(1, height_ >> k);
        program_.set("u_from_map", k == 1 ? 1 : 0);
        glProgramUniform2i(program_.id(), program_.location("u_source_size"), src_w, src_h);
        glProgramUniform2i(program_.id(), program_.location("u_size"), w, h);
        if (k > 1) glBindImageTexture(0, levels_.id(), k - 2, GL_TRUE, 0, GL_READ_ONLY, GL_R32F);
        glBindImageTexture(1, levels_.id(), k - 1, GL_TRUE, 0, GL_WRITE_ONLY, GL_R32F);
        glDispatchCompute(static_cast<GLuint>((w + 7) / 8), static_cast<GLuint>((h + 7) / 8), 1);
        glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
        src_w = w;
        src_h = h;
    }
}

}  // namespace lc
