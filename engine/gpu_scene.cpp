#include "engine/gpu_scene.h"

#include <cmath>
#include <cstddef>

namespace lc {

GpuScene::GpuScene(const Scene& scene)
    : scene_(scene), vertices_(Buffer::create()), indices_(Buffer::create()), vao_(VertexArray::create()) {
    std::vector<GpuVertex> vertices;
    std::vector<std::uint32_t> indices;
    for (const Mesh& m : scene.meshes) {
        GpuDraw d;
        d.first_index = static_cast<GLuint>(indices.size());
        d.index_count = static_cast<GLsizei>(m.indices.size());
        d.base_vertex = static_cast<GLint>(vertices.size());
        d.material = m.material;
        for (std::size_t v = 0; v < m.positions.size(); ++v)
            vertices.push_back({m.positions[v], m.normals[v], m.uv0.empty() ? glm::vec2(0) : m.uv0[v],
                                m.uv1.empty() ? glm::vec2(0) : m.uv1[v]});
        indices.insert(indices.end(), m.indices.begin(), m.indices.end());
        draws_.push_back(d);
    }
    glNamedBufferStorage(vertices_.id(), std::max<GLsizeiptr>(1, vertices.size() * sizeof(GpuVertex)),
                         vertices.empty() ? nullptr : vertices.data(), 0);
    glNamedBufferStorage(indices_.id(), std::max<GLsizeiptr>(1, indices.size() * sizeof(std::uint32_t)),
                         indices.empty() ? nullptr : indices.data(), 0);
    const GLuint vao = vao_.id();
    glVertexArrayVertexBuffer(vao, 0, vertices_.id(), 0, sizeof(GpuVertex));
    glVertexArrayElementBuffer(vao, indices_.id());
    auto attribute = [&](GLuint loc, GLint size, std::size_t offset) {
        glEnableVertexArrayAttrib(vao, loc);
        glVertexArrayAttribFormat(vao, loc, size, GL_FLOAT, GL_FALSE, static_cast<GLuint>(offset));
        glVertexArrayAttribBinding(vao, loc, 0);
    };
    attribute(0, 3, offsetof(GpuVertex, position));
    attribute(1, 3, offsetof(GpuVertex, normal));
    attribute(2, 2, offsetof(GpuVertex, uv0));
    attribute(3, 2, offsetof(GpuVertex, uv1));

    for (const Image& img : scene.images) {
        if (img.rgba.empty()) { textures_.emplace_back(); continue; }
        Texture t = Texture::create(GL_TEXTURE_2D);
        const int levels = 1 + static_cast<int>(std::log2(std::max(img.width, img.height)));
        glTextureStorage2D(t.id(), levels, GL_SRGB8_ALPHA8, img.width, img.height);
        glTextureSubImage2D(t.id(), 0, 0, 0, img.width, img.height, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba.data());
        glGenerateTextureMipmap(t.id());
        glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
        glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTextureParameteri(t.id(), GL_TEXTURE_WRAP_S, GL_REPEAT);
        glTextureParameteri(t.id(), GL_TEXTURE_WRAP_T, GL_REPEAT);
        textures_.push_back(std::move(t));
    }
    white_ = Texture::create(GL_TEXTURE_2D);
    const std::uint8_t white[4] = {255, 255, 255, 255};
    glTextureStorage2D(white_.id(), 1, GL_SRGB8_ALPHA8, 1, 1);
    glTextureSubImage2D(white_.id(), 0, 0, 0, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, white);
}

void GpuScene::draw(const GpuDraw& d) const {
    glDrawElementsBaseVertex(GL_TRIANGLES, d.index_count, GL_UNSIGNED_INT,
                             reinterpret_cast<const void*>(static_cast<std::uintptr_t>(d.first_index) * 4),
                             d.base_vertex);
}

void GpuScene::cull_as_viewers_see(const Material& m) {
    if (m.double_sided) {
        glDisable(GL_CULL_FACE);
    } else {
        glEnable(GL_CULL_FACE);
        glCullFace(GL_BACK);
        glFrontFace(GL_CCW);
    }
}

void GpuScene::draw_all() const {
    for (const GpuDraw& d : draws_) draw(d);
}

void GpuScene::bind_material(const Program& program, const Material& m) const {
    program.set("u_base_color", m.base_color);
    program.set("u_metallic", m.metallic);
    program.set("u_roughness", m.roughness);
    program.set("u_emission", m.emission());
    program.set("u_alpha_mask", m.alpha_mode == AlphaMode::Opaque ? 0 : 1);
    program.set("u_alpha_cutoff", m.alpha_mode == AlphaMode::Mask ? m.alpha_cutoff : 0.5f);
    glBindTextureUnit(0, base_color_texture(m));
}

GLuint GpuScene::base_color_texture(const Material& m) const {
    if (m.base_color_image >= 0 && m.base_color_image < static_cast<int>(textures_.size()) &&
        textures_[m.base_color_image])
        return textures_[m.base_color_image].id();
    return white_.id();
}

}  // namespace lc
