// Saves the GL state a pass changes and restores it when the pass is done,
// so no pass leaves global state changed behind it.
#pragma once

#include <epoxy/gl.h>

namespace lc {

class ScopedGlState {
public:
    ScopedGlState() {
        glGetIntegerv(GL_VIEWPORT, viewport_);
        glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &draw_fbo_);
        glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &read_fbo_);
        glGetIntegerv(GL_CURRENT_PROGRAM, &program_);
        glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &vao_);
        depth_test_ = glIsEnabled(GL_DEPTH_TEST);
        cull_face_ = glIsEnabled(GL_CULL_FACE);
        polygon_offset_ = glIsEnabled(GL_POLYGON_OFFSET_FILL);
        blend_ = glIsEnabled(GL_BLEND);
        scissor_ = glIsEnabled(GL_SCISSOR_TEST);
        glGetIntegerv(GL_DEPTH_FUNC, &depth_func_);
        glGetIntegerv(GL_CULL_FACE_MODE, &cull_mode_);   // GpuScene::cull_as_viewers_see sets both
        glGetIntegerv(GL_FRONT_FACE, &front_face_);
        glGetBooleanv(GL_DEPTH_WRITEMASK, &depth_mask_);
        glGetBooleanv(GL_COLOR_WRITEMASK, color_mask_);
        glGetFloatv(GL_COLOR_CLEAR_VALUE, clear_color_);
    }
    ~ScopedGlState() {
        glViewport(viewport_[0], viewport_[1], viewport_[2], viewport_[3]);
        // A saved object may have been deleted while bound (it stays current
        // until replaced): restore it only if it still exists.
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, glIsFramebuffer(draw_fbo_) ? draw_fbo_ : 0);
        glBindFramebuffer(GL_READ_FRAMEBUFFER, glIsFramebuffer(read_fbo_) ? read_fbo_ : 0);
        glUseProgram(glIsProgram(program_) ? program_ : 0);
        glBindVertexArray(glIsVertexArray(vao_) ? vao_ : 0);
        set(GL_DEPTH_TEST, depth_test_);
        set(GL_CULL_FACE, cull_face_);
        set(GL_POLYGON_OFFSET_FILL, polygon_offset_);
        set(GL_BLEND, blend_);
        set(GL_SCISSOR_TEST, scissor_);
        glDepthFunc(depth_func_);
        glCullFace(static_cast<GLenum>(cull_mode_));
        glFrontFace(static_cast<GLenum>(front_face_));
        glDepthMask(depth_mask_);
        glColorMask(color_mask_[0], color_mask_[1], color_mask_[2], color_mask_[3]);
        glClearColor(clear_color_[0], clear_color_[1], clear_color_[2], clear_color_[3]);
    }
    ScopedGlState(const ScopedGlState&) = delete;
    ScopedGlState& operator=(const ScopedGlState&) = delete;

private:
    static void set(GLenum cap, GLboolean on) { on ? glEnable(cap) : glDisable(cap); }
    GLint viewport_[4] = {}, draw_fbo_ = 0, read_fbo_ = 0, program_ = 0, vao_ = 0, depth_func_ = GL_LESS, cull_mode_ = GL_BACK, front_face_ = GL_CCW;
    GLboolean depth_test_ = 0, cull_face_ = 0, polygon_offset_ = 0, blend_ = 0, scissor_ = 0, depth_mask_ = 1;
    GLboolean color_mask_[4] = {1, 1, 1, 1};
    GLfloat clear_color_[4] = {};
};

}  // namespace lc
