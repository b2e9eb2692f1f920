#include "gi/direction_smoothing.h"

namespace lc {

DirectionSmoothing::DirectionSmoothing(int resolution)
    : resolution_(resolution), program_({{GL_COMPUTE_SHADER, "direction_smooth.comp"}}) {}

void DirectionSmoothing::run(const TexelGBuffer& tsg, GLuint buried, GLuint traced, GLuint smoothed, int radius,
                             StageTimer* timer) {
    StageScope stage(timer, "smooth_direction");
    program_.use();
    program_.set("u_resolution", resolution_);
    program_.set("u_radius", radius);
    tsg.bind();
    glBindImageTexture(0, traced, 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA16F);
    glBindImageTexture(1, buried, 0, GL_FALSE, 0, GL_READ_ONLY, GL_R8);
    glBindImageTexture(2, smoothed, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA16F);
    const GLuint groups = (resolution_ + 7) / 8;
    glDispatchCompute(groups, groups, 1);
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
}

}  // namespace lc
