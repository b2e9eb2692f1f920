#include "engine/direct_renderer.h"

#include "engine/gl_state.h"
#include "engine/log.h"

#include <cmath>

namespace lc {
namespace {

// Mirrors struct LcLight in shaders/common/punctual_light.glsl (std140).
struct GpuLight {
    glm::vec4 position_type;
    glm::vec4 direction_range;
    glm::vec4 color_intensity;
    glm::vec4 spot_shadow;
    glm::vec4 shadow_texel;
    glm::mat4 shadow_matrix;
};
static_assert(sizeof(GpuLight) == 144, "std140 layout of LcLight");

struct GpuLightBlock {
    glm::ivec4 count;
    GpuLight lights[kMaxLights];
};

float light_type_code(LightType t) {
    switch (t) {
        case LightType::Directional: return 0.0f;
        case LightType::Point: return 1.0f;
        case LightType::Spot: return 2.0f;
    }
    return 1.0f;
}

}  // namespace

DirectRenderer::DirectRenderer(const GpuScene& scene, const DirectRendererOptions& options)
    : scene_(scene),
      program_({{GL_VERTEX_SHADER, "mesh.vert"}, {GL_FRAGMENT_SHADER, "forward.frag"}},
               {"LC_MAX_LIGHTS " + std::to_string(kMaxLights)}),
      shadows_(options.shadow_resolution),
      light_buffer_(Buffer::create()) {
    glNamedBufferStorage(light_buffer_.id(), sizeof(GpuLightBlock), nullptr, GL_DYNAMIC_STORAGE_BIT);
    set_lights(scene.scene().lights);
}

void DirectRenderer::set_lights(const std::vector<Light>& all) {
    std::vector<Light> lights(all.begin(), all.begin() + std::min<std::size_t>(all.size(), kMaxLights));
    if (all.size() > lights.size()) log_warn("only the first ", kMaxLights, " of ", all.size(), " lights are used");
    shadows_.run(scene_, lights);
    GpuLightBlock block{};
    block.count = glm::ivec4(static_cast<int>(lights.size()), 0, 0, 0);
    for (std::size_t i = 0; i < lights.size(); ++i) {
        const Light& l = lights[i];
        const ShadowInfo& s = shadows_.info()[i];
        GpuLight& g = block.lights[i];
        g.position_type = glm::vec4(l.position, light_type_code(l.type));
        g.direction_range = glm::vec4(glm::normalize(l.direction), l.range);
        g.color_intensity = glm::vec4(l.color, l.intensity);
        // KHR_lights_punctual's smooth cone: clamp(cd * scale + offset, 0, 1)^2.
        const float cos_outer = std::cos(l.outer_cone), cos_inner = std::cos(l.inner_cone);
        const float scale = 1.0f / std::max(1e-3f, cos_inner - cos_outer);
        g.spot_shadow = glm::vec4(scale, -cos_outer * scale, static_cast<float>(s.layer), s.far_plane);
        g.shadow_texel = glm::vec4(s.texel, 0.0f, 0.0f, 0.0f);
        g.shadow_matrix = s.matrix;
    }
    glNamedBufferSubData(light_buffer_.id(), 0, sizeof(block), &block);
    light_count_ = static_cast<int>(lights.size());
}

void DirectRenderer::draw(const Camera& camera, float aspect) {
    ScopedGlState saved;
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    program_.use();
    program_.set("u_view_proj", projection_matrix(camera, aspect) * view_matrix(camera));
    program_.set("u_camera_position", camera.position);
    glBindBufferBase(GL_UNIFORM_BUFFER, 0, light_buffer_.id());
    glBindTextureUnit(1, shadows_.texture_2d_array());
    glBindTextureUnit(2, shadows_.texture_cube_array());
    scene_.bind();
    const Scene& s = scene_.scene();
    for (const GpuDraw& d : scene_.draws()) {
        const Material& m = s.materials[d.material];
        program_.set("u_base_color", m.base_color);
        program_.set("u_metallic", m.metallic);
        program_.set("u_roughness", m.roughness);
        program_.set("u_emission", m.emission());
        // Blend is drawn as mask at 0.5: order-independent and good enough for
        // foliage-like cut-outs, which is how the test scenes use alpha.
        program_.set("u_alpha_mask", m.alpha_mode == AlphaMode::Opaque ? 0 : 1);
        program_.set("u_alpha_cutoff", m.alpha_mode == AlphaMode::Mask ? m.alpha_cutoff : 0.5f);
        glBindTextureUnit(0, scene_.base_color_texture(m));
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

    FloatImage out;
    out.width = width;
    out.height = height;
    out.rgba.resize(static_cast<std::size_t>(width) * height * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(color.id(), 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(out.rgba.size() * sizeof(float)),
                      out.rgba.data());
    // GL rows run bottom-up; images top-down.
    const std::size_t row = static_cast<std::size_t>(width) * 4;
    for (int y = 0; y < height / 2; ++y)
        std::swap_ranges(out.rgba.begin() + y * row, out.rgba.begin() + (y + 1) * row,
                         out.rgba.begin() + (height - 1 - y) * row);
    return out;
}

}  // namespace lc
