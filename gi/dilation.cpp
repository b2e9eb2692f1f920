#include "gi/dilation.h"

namespace lc {

Dilation::Dilation(int resolution)
    : resolution_(resolution),
      seed_({{GL_COMPUTE_SHADER, "dilate_seed.comp"}}),
      step_({{GL_COMPUTE_SHADER, "dilate.comp"}}),
      scratch_(Texture::create(GL_TEXTURE_2D)) {
    glTextureStorage2D(scratch_.id(), 1, GL_RGBA16F, resolution, resolution);
    for (Texture& t : filled_) {
        t = Texture::create(GL_TEXTURE_2D);
        glTextureStorage2D(t.id(), 1, GL_R8, resolution, resolution);
    }
}

void Dilation::run(const TexelGBuffer& tsg, GLuint buried, GLuint lightmap, int steps, StageTimer* timer,
                   const char* stage_name) {
    StageScope stage(timer, stage_name);
    const GLuint groups = (resolution_ + 7) / 8;
    seed_.use();
    seed_.set("u_resolution", resolution_);
    tsg.bind();
    glBindImageTexture(1, buried, 0, GL_FALSE, 0, GL_READ_ONLY, GL_R8);
    glBindImageTexture(3, filled_[0].id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_R8);
    glDispatchCompute(groups, groups, 1);
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);

    step_.use();
    step_.set("u_resolution", resolution_);
    // Ping-pong between the lightmap and the scratch texture; an even number
    // of steps ends in the lightmap.
    const int total = steps + (steps % 2);
    GLuint images[2] = {lightmap, scratch_.id()};
    for (int i = 0; i < total; ++i) {
        const int src = i % 2, dst = 1 - src;
        glBindImageTexture(0, images[src], 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA16F);
        glBindImageTexture(1, filled_[src].id(), 0, GL_FALSE, 0, GL_READ_ONLY, GL_R8);
        glBindImageTexture(2, images[dst], 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA16F);
        glBindImageTexture(3, filled_[dst].id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_R8);
        glDispatchCompute(groups, groups, 1);
        glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    }
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);
}

}  // namespace lc
