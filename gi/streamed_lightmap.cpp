#include "gi/streamed_lightmap.h"

namespace lc {

StreamedLightmap::StreamedLightmap(int resolution, bool directional)
    : resolution_(resolution),
      program_({{GL_COMPUTE_SHADER, "stream_in_view.comp"}}),
      lightmap_(create_texture_2d(GL_RGBA16F, resolution, resolution, GL_LINEAR)),
      changed_(Buffer::create()),
      dilation_(resolution) {
    glNamedBufferStorage(changed_.id(), sizeof(GLuint), nullptr, GL_DYNAMIC_STORAGE_BIT);
    if (directional) direction_ = create_texture_2d(GL_RGBA16F, resolution, resolution, GL_LINEAR);
}

void StreamedLightmap::hold(GLuint lightmap, GLuint direction) {
    if (holding_) return;
    const auto copy = [&](GLuint from, GLuint to) {
        glCopyImageSubData(from, GL_TEXTURE_2D, 0, 0, 0, 0, to, GL_TEXTURE_2D, 0, 0, 0, 0, resolution_, resolution_, 1);
    };
    copy(lightmap, lightmap_.id());
    if (direction && direction_) copy(direction, direction_.id());
    holding_ = true;
}

std::size_t StreamedLightmap::follow_in_view(const TexelGBuffer& tsg, GLuint buried, GLuint in_view, GLuint lightmap,
                                             GLuint direction, int dilate_steps, StageTimer* timer) {
    if (!holding_) return 0;
    GLuint changed = 0;
    {
        StageScope stage(timer, "stream_in_view");
        const bool with_direction = direction && direction_;
        program_.use();
        program_.set("u_resolution", resolution_);
        program_.set("u_with_direction", with_direction ? 1 : 0);
        glBindImageTexture(0, in_view, 0, GL_FALSE, 0, GL_READ_ONLY, GL_R8UI);
        glBindImageTexture(1, lightmap, 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA16F);
        glBindImageTexture(2, lightmap_.id(), 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA16F);
        // Unused without a direction, but every image unit the shader declares must be bound.
        glBindImageTexture(3, with_direction ? direction : lightmap, 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA16F);
        glBindImageTexture(4, with_direction ? direction_.id() : lightmap_.id(), 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA16F);
        glNamedBufferSubData(changed_.id(), 0, sizeof(changed), &changed);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, changed_.id());
        const GLuint groups = static_cast<GLuint>((resolution_ + 7) / 8);
        glDispatchCompute(groups, groups, 1);
        glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
        glGetNamedBufferSubData(changed_.id(), 0, sizeof(changed), &changed);
    }
    // Padding follows the texels it is dilated from: nothing to redo when none changed.
    if (changed == 0) return 0;
    dilation_.run(tsg, buried, lightmap_.id(), dilate_steps, timer, "stream_dilate");
    if (direction && direction_) dilation_.run(tsg, buried, direction_.id(), dilate_steps, timer, "stream_dilate");
    return changed;
}

}  // namespace lc
