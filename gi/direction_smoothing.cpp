#include "gi/direction_smoothing.h"

namespace lc {

DirectionSmoothing::DirectionSmoothing(int resolution)
    : resolution_(resolution), program_({{GL_COMPUTE_SHADER, "direction_smooth.comp"}}) {}

void DirectionSmoothing::run(const TexelGBuffer& tsg, GLuint buried, GLuint traced, GLuint smoothed, int radius,
                             StageTimer* timer, GLuint texel_list, std::size_t listed) {
    StageScope stage(timer, "smooth_direction");
    const std::size_t texels = std::size_t(resolution_) * resolution_;
    const std::size_t window = std::size_t(2 * radius + 1) * (2 * radius + 1);
    // A listed texel redoes its whole window of texels (a window of taps
    // each): worth it while that is less than one pass over every texel.
    const bool from_list = texel_list != 0 && listed > 0 && listed * window < texels;
    program_.use();
    program_.set("u_resolution", resolution_);
    program_.set("u_radius", radius);
    program_.set("u_from_list", from_list ? 1 : 0);
    tsg.bind();
    glBindImageTexture(0, traced, 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA16F);
    glBindImageTexture(1, buried, 0, GL_FALSE, 0, GL_READ_ONLY, GL_R8);
    glBindImageTexture(2, smoothed, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA16F);
    if (from_list) {
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, texel_list);
        glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, texel_list);
        glDispatchComputeIndirect(0);   // the list header: groups of 64
        glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
    } else {
        glDispatchCompute(static_cast<GLuint>((texels + 63) / 64), 1, 1);
    }
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
}

}  // namespace lc
