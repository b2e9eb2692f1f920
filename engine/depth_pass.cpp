#include "engine/depth_pass.h"

namespace lc {

DepthPass::DepthPass()
    : opaque_({{GL_VERTEX_SHADER, "mesh.vert"}, {GL_FRAGMENT_SHADER, "depth_only.frag"}}),
      masked_({{GL_VERTEX_SHADER, "mesh.vert"}, {GL_FRAGMENT_SHADER, "depth_only.frag"}}, {"LC_ALPHA_MASK 1"}) {}

void DepthPass::draw(const GpuScene& scene, const glm::mat4& view_proj) const {
    opaque_.set("u_view_proj", view_proj);
    masked_.set("u_view_proj", view_proj);
    scene.bind();
    const Scene& s = scene.scene();
    const Program* current = nullptr;
    for (const GpuDraw& d : scene.draws()) {
        const Material& m = s.materials[d.material];
        const Program& p = m.alpha_mode == AlphaMode::Opaque ? opaque_ : masked_;
        if (&p != current) {
            p.use();
            current = &p;
        }
        if (&p == &masked_) scene.bind_material(p, m);
        GpuScene::cull_as_viewers_see(m);
        scene.draw(d);
    }
}

}  // namespace lc
