// The scene uploaded to GL: one interleaved vertex buffer and one index
// buffer for all meshes, a draw range per mesh, and the base colour textures.
// Passes (shadow maps, forward shading, later the TSG and voxelizer) draw from it.
#pragma once

#include "engine/gl_objects.h"
#include "engine/scene.h"
#include "engine/shader.h"

#include <vector>

namespace lc {

// Vertex layout shared by every pass: attribute locations 0..3.
struct GpuVertex {
    glm::vec3 position;   // location 0
    glm::vec3 normal;     // location 1
    glm::vec2 uv0;        // location 2
    glm::vec2 uv1;        // location 3 (lightmap UV; 0 when not atlased)
};

struct GpuDraw {
    GLuint first_index = 0;   // into the index buffer
    GLsizei index_count = 0;
    GLint base_vertex = 0;
    int material = 0;
};

class GpuScene {
public:
    explicit GpuScene(const Scene& scene);

    void bind() const { glBindVertexArray(vao_.id()); }
    const std::vector<GpuDraw>& draws() const { return draws_; }
    void draw(const GpuDraw& d) const;
    void draw_all() const;

    // The material's base colour texture, or a 1x1 white one.
    GLuint base_color_texture(const Material& m) const;
    // Sets the material uniforms every pass shares (u_base_color, u_metallic,
    // u_roughness, u_emission, u_alpha_mask, u_alpha_cutoff; those a program
    // lacks are skipped) and binds the base colour texture to unit 0. Blend is
    // treated as a mask at 0.5: order-independent, and how the test scenes'
    // cut-outs (foliage, chains) use alpha.
    void bind_material(const Program& program, const Material& m) const;
    // What a viewer sees of a material, as glTF says: a single-sided
    // material's back faces (clockwise on screen) are culled, a double-sided
    // one draws both. Passes that need every face (voxels, shadows, the TSG)
    // leave culling off instead.
    static void cull_as_viewers_see(const Material& m);
    const Scene& scene() const { return scene_; }

private:
    const Scene& scene_;
    Buffer vertices_, indices_;
    VertexArray vao_;
    std::vector<GpuDraw> draws_;
    std::vector<Texture> textures_;   // one per Scene::images entry (may be empty names)
    Texture white_;
};

}  // namespace lc
