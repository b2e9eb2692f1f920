#include "engine/mesh_builder.h"

#include <cmath>

namespace lc {

MeshBuilder& MeshBuilder::quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, int divisions) {
    const int n = std::max(divisions, 1);
    const glm::vec3 normal = glm::normalize(glm::cross(b - a, d - a));
    const auto base = static_cast<std::uint32_t>(mesh_.positions.size());
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const float u = float(i) / n, v = float(j) / n;
            // Bilinear so that non-planar input still closes up.
            mesh_.positions.push_back(glm::mix(glm::mix(a, b, u), glm::mix(d, c, u), v));
            mesh_.normals.push_back(normal);
            mesh_.uv0.emplace_back(u, v);
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const std::uint32_t p = base + j * (n + 1) + i;
            const std::uint32_t q = p + 1, r = p + n + 2, s = p + n + 1;
            mesh_.indices.insert(mesh_.indices.end(), {p, q, r, p, r, s});
        }
    return *this;
}

MeshBuilder& MeshBuilder::box(glm::vec3 lo, glm::vec3 hi, float yaw, bool bottom) {
    const glm::vec3 centre = 0.5f * (lo + hi);
    const float c = std::cos(yaw), s = std::sin(yaw);
    auto p = [&](float x, float y, float z) {
        const glm::vec3 local = glm::vec3(x, y, z) - centre;
        return centre + glm::vec3(c * local.x + s * local.z, local.y, -s * local.x + c * local.z);
    };
    const float x0 = lo.x, y0 = lo.y, z0 = lo.z, x1 = hi.x, y1 = hi.y, z1 = hi.z;
    quad(p(x0, y0, z1), p(x1, y0, z1), p(x1, y1, z1), p(x0, y1, z1));  // +z
    quad(p(x1, y0, z0), p(x0, y0, z0), p(x0, y1, z0), p(x1, y1, z0));  // -z
    quad(p(x1, y0, z1), p(x1, y0, z0), p(x1, y1, z0), p(x1, y1, z1));  // +x
    quad(p(x0, y0, z0), p(x0, y0, z1), p(x0, y1, z1), p(x0, y1, z0));  // -x
    quad(p(x0, y1, z1), p(x1, y1, z1), p(x1, y1, z0), p(x0, y1, z0));  // +y
    if (bottom) quad(p(x0, y0, z0), p(x1, y0, z0), p(x1, y0, z1), p(x0, y0, z1));  // -y
    return *this;
}

}  // namespace lc
