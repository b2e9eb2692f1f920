#include "engine/scene.h"

#include <limits>

namespace lc {

std::size_t Scene::triangle_count() const {
    std::size_t n = 0;
    for (const Mesh& m : meshes) n += m.triangle_count();
    return n;
}

Bounds Scene::bounds() const {
    Bounds b;
    b.min = glm::vec3(std::numeric_limits<float>::max());
    b.max = glm::vec3(std::numeric_limits<float>::lowest());
    bool any = false;
    for (const Mesh& m : meshes)
        for (const glm::vec3& p : m.positions) {
            b.min = glm::min(b.min, p);
            b.max = glm::max(b.max, p);
            any = true;
        }
    if (!any) return Bounds{};
    return b;
}

bool Scene::has_lightmap_uv() const {
    for (const Mesh& m : meshes)
        if (m.uv1.size() != m.positions.size()) return false;
    return !meshes.empty();
}

}  // namespace lc
