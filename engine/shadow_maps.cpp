#include "engine/shadow_maps.h"

#include "engine/gl_state.h"

#include <glm/gtc/matrix_transform.hpp>

namespace lc {
namespace {

glm::vec3 any_perpendicular(const glm::vec3& d) {
    return std::abs(d.y) < 0.99f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
}

Texture make_depth_array(GLenum target, int resolution, int layers) {
    Texture t = Texture::create(target);
    glTextureStorage3D(t.id(), 1, GL_DEPTH_COMPONENT32F, resolution, resolution, std::max(layers, target == GL_TEXTURE_CUBE_MAP_ARRAY ? 6 : 1));
    glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(t.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(t.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTextureParameteri(t.id(), GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    glTextureParameteri(t.id(), GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    return t;
}

}  // namespace

ShadowMaps::ShadowMaps(int resolution)
    : resolution_(resolution),
      program_({{GL_VERTEX_SHADER, "mesh.vert"}, {GL_FRAGMENT_SHADER, "shadow_depth.frag"}}),
      fbo_(Framebuffer::create()) {
    allocate(1, 1);
}

void ShadowMaps::allocate(int layers_2d, int cube_layers) {
    layers_2d = std::max(layers_2d, 1);
    cube_layers = std::max(cube_layers, 1);
    if (layers_2d != layers_2d_) maps_2d_ = make_depth_array(GL_TEXTURE_2D_ARRAY, resolution_, layers_2d);
    if (cube_layers != cube_layers_) maps_cube_ = make_depth_array(GL_TEXTURE_CUBE_MAP_ARRAY, resolution_, cube_layers * 6);
    layers_2d_ = layers_2d;
    cube_layers_ = cube_layers;
}

void ShadowMaps::run(const GpuScene& scene, const std::vector<Light>& lights) {
    const Bounds b = scene.scene().bounds();
    const glm::vec3 centre = b.center();
    const float radius = std::max(b.radius(), 1e-6f);
    int n2d = 0, ncube = 0;
    for (const Light& l : lights) (l.type == LightType::Point ? ncube : n2d)++;
    allocate(n2d, ncube);

    ScopedGlState saved;
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_CULL_FACE);   // thin walls need both faces in the map
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.5f, 2.0f);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_.id());
    glViewport(0, 0, resolution_, resolution_);
    program_.use();
    scene.bind();

    info_.assign(lights.size(), ShadowInfo{});
    int next_2d = 0, next_cube = 0;
    for (std::size_t i = 0; i < lights.size(); ++i) {
        const Light& l = lights[i];
        ShadowInfo& s = info_[i];
        if (l.type == LightType::Directional) {
            const glm::vec3 eye = centre - l.direction * radius * 2.0f;
            const glm::mat4 view = glm::lookAt(eye, centre, any_perpendicular(l.direction));
            const glm::mat4 proj = glm::ortho(-radius, radius, -radius, radius, radius * 0.5f, radius * 3.5f);
            s.matrix = proj * view;
            s.texel = 2.0f * radius / resolution_;
            s.layer = next_2d++;
            render_layer(scene, maps_2d_.id(), s.layer, s.matrix, false, eye, 1.0f);
        } else if (l.type == LightType::Spot) {
            const float dist = glm::length(centre - l.position) + radius;
            const float near_plane = std::max(dist * 1e-4f, 1e-6f);
            const float fov = std::min(2.0f * l.outer_cone + 0.05f, glm::radians(170.0f));
            const glm::mat4 view = glm::lookAt(l.position, l.position + l.direction, any_perpendicular(l.direction));
            s.matrix = glm::perspective(fov, 1.0f, near_plane, dist) * view;
            s.texel = 2.0f * std::tan(fov * 0.5f) / resolution_;
            s.layer = next_2d++;
            render_layer(scene, maps_2d_.id(), s.layer, s.matrix, false, l.position, 1.0f);
        } else {
            const float far_plane = glm::length(centre - l.position) + radius;
            const float near_plane = std::max(far_plane * 1e-4f, 1e-6f);
            const glm::mat4 proj = glm::perspective(glm::half_pi<float>(), 1.0f, near_plane, far_plane);
            // Cube map face order +X, -X, +Y, -Y, +Z, -Z with GL's up vectors.
            static const glm::vec3 dirs[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
            static const glm::vec3 ups[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
            s.layer = next_cube++;
            s.far_plane = far_plane;
            s.texel = 2.0f / resolution_;
            for (int f = 0; f < 6; ++f) {
                const glm::mat4 view = glm::lookAt(l.position, l.position + dirs[f], ups[f]);
                render_layer(scene, maps_cube_.id(), s.layer * 6 + f, proj * view, true, l.position, far_plane);
            }
        }
    }
}

void ShadowMaps::render_layer(const GpuScene& scene, GLuint texture, int layer, const glm::mat4& view_proj,
                              bool linear_depth, const glm::vec3& light_position, float far_plane) {
    glNamedFramebufferTextureLayer(fbo_.id(), GL_DEPTH_ATTACHMENT, texture, 0, layer);
    glNamedFramebufferDrawBuffer(fbo_.id(), GL_NONE);
    glClear(GL_DEPTH_BUFFER_BIT);
    program_.set("u_view_proj", view_proj);
    program_.set("u_linear_depth", linear_depth ? 1 : 0);
    program_.set("u_light_position", light_position);
    program_.set("u_far", far_plane);
    const Scene& s = scene.scene();
    for (const GpuDraw& d : scene.draws()) {
        scene.bind_material(program_, s.materials[d.material]);
        scene.draw(d);
    }
}

}  // namespace lc
