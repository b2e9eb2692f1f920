// Shadow maps for the scene's punctual lights: an orthographic map fitted to
// the scene for each directional light, a perspective map covering the cone
// for each spot light (both layers of one 2D depth array), and six faces of a
// cube map array layer for each point light.
#pragma once

#include "engine/gl_objects.h"
#include "engine/gpu_scene.h"
#include "engine/shader.h"

#include <vector>

namespace lc {

struct ShadowInfo {
    int layer = -1;              // layer in its texture (-1: no shadow)
    glm::mat4 matrix{1.0f};      // world -> clip (directional, spot)
    float far_plane = 1.0f;      // point lights: distance normalization
    float texel = 0.0f;          // world size of a texel (directional) or per unit distance
};

class ShadowMaps {
public:
    explicit ShadowMaps(int resolution = 1024);

    // Renders every light's map. Lights beyond the engine's maximum get none.
    void run(const GpuScene& scene, const std::vector<Light>& lights);

    const std::vector<ShadowInfo>& info() const { return info_; }
    GLuint texture_2d_array() const { return maps_2d_.id(); }
    GLuint texture_cube_array() const { return maps_cube_.id(); }
    int resolution() const { return resolution_; }

private:
    void allocate(int layers_2d, int cube_layers);
    void render_layer(const GpuScene& scene, GLuint texture, int layer, const glm::mat4& view_proj,
                      bool linear_depth, const glm::vec3& light_position, float far_plane);

    int resolution_;
    Program program_;
    Framebuffer fbo_;
    Texture maps_2d_, maps_cube_;
    int layers_2d_ = 0, cube_layers_ = 0;
    std::vector<ShadowInfo> info_;
};

}  // namespace lc
