#include "engine/direct_renderer.h"

#include "engine/gl_state.h"
#include "engine/log.h"
#include "engine/texture_readback.h"

namespace lc {

DirectRenderer::DirectRenderer(const GpuScene& scene, const DirectRendererOptions& options)
    : scene_(scene), lights_(options.shadow_resolution), depth_prepass_(options.depth_prepass) {
    set_lights(scene.scene().lights);
}

void DirectRenderer::set_lights(const std::vector<Light>& lights) { lights_.update(scene_, lights); }

bool DirectRenderer::uses_depth_prepass() const {
    if (depth_prepass_ == DepthPrepass::Auto) return gi_ && gi_->traces_per_pixel();
    return depth_prepass_ == DepthPrepass::On;
}

void DirectRenderer::draw(const Camera& camera, float aspect) {
    const int mode = gi_ ? gi_->mode() : 0;
    const bool prepass = uses_depth_prepass();
    if (mode != program_mode_ || prepass != program_early_z_) {
        std::vector<std::string> defines = {LightSet::max_lights_define(), "LC_GI_MODE " + std::to_string(mode)};
        if (prepass) defines.push_back("LC_EARLY_DEPTH_TEST 1");
        program_ = Program({{GL_VERTEX_SHADER, "mesh.vert"}, {GL_FRAGMENT_SHADER, "forward.frag"}}, defines);
        program_mode_ = mode;
        program_early_z_ = prepass;
    }
    const glm::mat4 view_proj = projection_matrix(camera, aspect) * view_matrix(camera);
    const Scene& s = scene_.scene();
    ScopedGlState saved;
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    if (prepass) {
        // Depth of the nearest surface (cut-outs are holes, as in shading);
        // shading then runs for that surface only (LEQUAL, no depth writes).
        if (!depth_pass_) depth_pass_ = std::make_unique<DepthPass>();
        glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        depth_pass_->draw(scene_, view_proj);
        glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        glDepthFunc(GL_LEQUAL);
        glDepthMask(GL_FALSE);
    }
    program_.use();
    program_.set("u_view_proj", view_proj);
    program_.set("u_camera_position", camera.position);
    program_.set("u_output", static_cast<int>(output_));
    lights_.bind();
    if (gi_) gi_->bind(program_);
    scene_.bind();
    for (const GpuDraw& d : scene_.draws()) {
        scene_.bind_material(program_, s.materials[d.material]);
        GpuScene::cull_as_viewers_see(s.materials[d.material]);
        scene_.draw(d);
    }
}

FloatImage DirectRenderer::render(const Camera& camera, int width, int height) {
    ScopedGlState saved;
    Framebuffer fbo = Framebuffer::create();
    Texture color = Texture::create(GL_TEXTURE_2D);
    Texture depth = Texture::create(GL_TEXTURE_2D);
    glTextureStorage2D(color.id(), 1, GL_RGBA32F, width, height);
    glTextureStorage2D(depth.id(), 1, GL_DEPTH_COMPONENT32F, width, height);
    glNamedFramebufferTexture(fbo.id(), GL_COLOR_ATTACHMENT0, color.id(), 0);
    glNamedFramebufferTexture(fbo.id(), GL_DEPTH_ATTACHMENT, depth.id(), 0);
    if (glCheckNamedFramebufferStatus(fbo.id(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw std::runtime_error("render target is incomplete");
    glBindFramebuffer(GL_FRAMEBUFFER, fbo.id());
    glViewport(0, 0, width, height);
    const float clear[4] = {0, 0, 0, 1};
    const float one = 1.0f;
    glClearNamedFramebufferfv(fbo.id(), GL_COLOR, 0, clear);
    glClearNamedFramebufferfv(fbo.id(), GL_DEPTH, 0, &one);
    draw(camera, static_cast<float>(width) / height);

    FloatImage out = read_texture_rgba(color.id(), width, height);
    // GL rows run bottom-up; images top-down.
    const std::size_t row = static_cast<std::size_t>(width) * 4;
    for (int y = 0; y < height / 2; ++y)
        std::swap_ranges(out.rgba.begin() + y * row, out.rgba.begin() + (y + 1) * row,
                         out.rgba.begin() + (height - 1 - y) * row);
    return out;
}

}  // namespace lc
