#include "gi/texel_gbuffer.h"

#include "engine/gl_state.h"

#include <stdexcept>
#include <vector>

namespace lc {
namespace {

Texture make_target(GLenum format, int resolution) { return create_texture_2d(format, resolution, resolution, GL_NEAREST); }

}  // namespace

TexelGBuffer::TexelGBuffer(int resolution)
    : resolution_(resolution),
      program_({{GL_VERTEX_SHADER, "tsg.vert"}, {GL_GEOMETRY_SHADER, "tsg.geom"}, {GL_FRAGMENT_SHADER, "tsg.frag"}}),
      fbo_(Framebuffer::create()),
      position_(make_target(GL_RGBA32F, resolution)),
      normal_(make_target(GL_RGBA16F, resolution)),
      albedo_(make_target(GL_RGBA8, resolution)),
      material_(make_target(GL_RGBA8, resolution)),
      emission_(make_target(GL_RGBA16F, resolution)),
      depth_(make_target(GL_DEPTH_COMPONENT32F, resolution)) {
    const GLuint fbo = fbo_.id();
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, position_.id(), 0);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT1, normal_.id(), 0);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT2, albedo_.id(), 0);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT3, material_.id(), 0);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT4, emission_.id(), 0);
    glNamedFramebufferTexture(fbo, GL_DEPTH_ATTACHMENT, depth_.id(), 0);
    const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2,
                              GL_COLOR_ATTACHMENT3, GL_COLOR_ATTACHMENT4};
    glNamedFramebufferDrawBuffers(fbo, 5, buffers);
    if (glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw std::runtime_error("TSG framebuffer is incomplete");
}

void TexelGBuffer::run(const GpuScene& scene, StageTimer* timer) {
    if (!scene.scene().has_lightmap_uv()) throw std::logic_error("TSG: the scene has no lightmap UVs (run the atlas first)");
    StageScope stage(timer, "tsg");
    ScopedGlState saved;
    const GLuint fbo = fbo_.id();
    const float zero[4] = {0, 0, 0, 0}, one = 1.0f;
    for (int i = 0; i < 5; ++i) glClearNamedFramebufferfv(fbo, GL_COLOR, i, zero);
    glClearNamedFramebufferfv(fbo, GL_DEPTH, 0, &one);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, resolution_, resolution_);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    program_.use();
    program_.set("u_resolution", static_cast<float>(resolution_));
    scene.bind();
    const Scene& s = scene.scene();
    for (const GpuDraw& d : scene.draws()) {
        scene.bind_material(program_, s.materials[d.material]);
        scene.draw(d);
    }
    ++generation_;
}

void TexelGBuffer::bind() const {
    glBindTextureUnit(kTsgPositionUnit, position_.id());
    glBindTextureUnit(kTsgNormalUnit, normal_.id());
    glBindTextureUnit(kTsgAlbedoUnit, albedo_.id());
    glBindTextureUnit(kTsgMaterialUnit, material_.id());
    glBindTextureUnit(kTsgEmissionUnit, emission_.id());
}

std::vector<float> TexelGBuffer::read_position() const {
    std::vector<float> data(static_cast<std::size_t>(resolution_) * resolution_ * 4);
    glGetTextureImage(position_.id(), 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(data.size() * sizeof(float)), data.data());
    return data;
}

std::size_t TexelGBuffer::count_valid() const {
    const std::vector<float> data = read_position();
    std::size_t n = 0;
    for (std::size_t i = 3; i < data.size(); i += 4) n += data[i] > 0.0f;
    return n;
}

}  // namespace lc
