#include "apps/studio/studio_view.h"

#include "engine/gl_state.h"

#include <chrono>
#include <stdexcept>

namespace lc {

void StudioView::ensure_targets(int width, int height) {
    if (hdr_fbo_ && width == width_ && height == height_) return;
    hdr_fbo_ = Framebuffer::create();
    color_ = Texture::create(GL_TEXTURE_2D);
    depth_ = Texture::create(GL_TEXTURE_2D);
    glTextureStorage2D(color_.id(), 1, GL_RGBA16F, width, height);
    glTextureParameteri(color_.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(color_.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTextureStorage2D(depth_.id(), 1, GL_DEPTH_COMPONENT32F, width, height);
    glNamedFramebufferTexture(hdr_fbo_.id(), GL_COLOR_ATTACHMENT0, color_.id(), 0);
    glNamedFramebufferTexture(hdr_fbo_.id(), GL_DEPTH_ATTACHMENT, depth_.id(), 0);
    if (glCheckNamedFramebufferStatus(hdr_fbo_.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw std::runtime_error("studio view: the HDR render target is incomplete");
    width_ = width;
    height_ = height;
}

void StudioView::draw(DirectRenderer& renderer, const Camera& camera, const ViewRect& rect, int framebuffer_height,
                      float exposure_ev) {
    if (rect.width <= 0 || rect.height <= 0) return;
    const auto start = std::chrono::steady_clock::now();
    ScopedGlState saved;
    ensure_targets(rect.width, rect.height);
    const float background[4] = {0.02f, 0.02f, 0.025f, 1.0f};
    const float one = 1.0f;
    glClearNamedFramebufferfv(hdr_fbo_.id(), GL_COLOR, 0, background);
    glClearNamedFramebufferfv(hdr_fbo_.id(), GL_DEPTH, 0, &one);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, hdr_fbo_.id());
    glViewport(0, 0, rect.width, rect.height);
    renderer.draw(camera, static_cast<float>(rect.width) / rect.height);

    display_.run(color_.id(), rect.width, rect.height, exposure_ev);
    if (!display_fbo_) display_fbo_ = Framebuffer::create();
    glNamedFramebufferTexture(display_fbo_.id(), GL_COLOR_ATTACHMENT0, display_.texture(), 0);
    glDisable(GL_SCISSOR_TEST);
    // GL windows count rows from the bottom.
    const int y0 = framebuffer_height - rect.y - rect.height;
    glBlitNamedFramebuffer(display_fbo_.id(), 0, 0, 0, rect.width, rect.height, rect.x, y0, rect.x + rect.width,
                           y0 + rect.height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    last_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace lc
