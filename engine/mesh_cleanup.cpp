#include "engine/mesh_cleanup.h"

#include <cmath>
#include <type_traits>

namespace lc {
namespace {

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

glm::vec3 face_normal(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
    return glm::normalize(glm::cross(b - a, c - a));
}

// Gives every triangle its own three vertices so each can carry a flat normal.
void unshare_with_flat_normals(Mesh& m) {
    Mesh flat;
    const std::size_t n = m.indices.size();
    flat.positions.reserve(n);
    flat.normals.reserve(n);
    for (std::size_t t = 0; t + 2 < n; t += 3) {
        const glm::vec3 normal = face_normal(m.positions[m.indices[t]], m.positions[m.indices[t + 1]],
                                             m.positions[m.indices[t + 2]]);
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t v = m.indices[t + k];
            flat.positions.push_back(m.positions[v]);
            flat.normals.push_back(normal);
            if (!m.uv0.empty()) flat.uv0.push_back(m.uv0[v]);
            if (!m.uv1.empty()) flat.uv1.push_back(m.uv1[v]);
            flat.indices.push_back(static_cast<std::uint32_t>(flat.indices.size()));
        }
    }
    m.positions = std::move(flat.positions);
    m.normals = std::move(flat.normals);
    m.uv0 = std::move(flat.uv0);
    m.uv1 = std::move(flat.uv1);
    m.indices = std::move(flat.indices);
}

// Drops vertices no kept triangle uses (e.g. the NaN ones), so bounds and
// uploads only see real geometry.
void drop_unused_vertices(Mesh& m) {
    constexpr std::uint32_t kUnused = 0xffffffffu;
    std::vector<std::uint32_t> remap(m.positions.size(), kUnused);
    std::uint32_t next = 0;
    for (std::uint32_t& i : m.indices) {
        if (remap[i] == kUnused) remap[i] = next++;
        i = remap[i];
    }
    if (next == m.positions.size()) {
        bool identity = true;
        for (std::size_t v = 0; v < remap.size() && identity; ++v) identity = remap[v] == v;
        if (identity) return;
    }
    auto compact = [&](auto& values) {
        if (values.size() != remap.size()) return;
        std::remove_reference_t<decltype(values)> out(next);
        for (std::size_t v = 0; v < remap.size(); ++v)
            if (remap[v] != kUnused) out[remap[v]] = values[v];
        values = std::move(out);
    };
    compact(m.positions);
    compact(m.normals);
    compact(m.uv0);
    compact(m.uv1);
}

}  // namespace

bool is_degenerate_triangle(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
    const glm::dvec3 e1 = glm::dvec3(b) - glm::dvec3(a), e2 = glm::dvec3(c) - glm::dvec3(a);
    const double scale = glm::dot(e1, e1) + glm::dot(e2, e2);
    const double area2 = glm::length(glm::cross(e1, e2));
    // Relative test so that it holds at any scene scale; slivers with an
    // aspect ratio above ~1e-6 survive.
    return !(scale > 0.0) || area2 <= 1e-7 * scale || !std::isfinite(area2);
}

CleanupResult cleanup_mesh(Mesh& m, bool had_normals) {
    CleanupResult r;
    std::vector<std::uint32_t> kept;
    kept.reserve(m.indices.size());
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        const std::uint32_t i0 = m.indices[t], i1 = m.indices[t + 1], i2 = m.indices[t + 2];
        const glm::vec3 &a = m.positions[i0], &b = m.positions[i1], &c = m.positions[i2];
        if (!finite(a) || !finite(b) || !finite(c)) { ++r.non_finite; continue; }
        if (i0 == i1 || i1 == i2 || i0 == i2 || is_degenerate_triangle(a, b, c)) { ++r.degenerate; continue; }
        kept.insert(kept.end(), {i0, i1, i2});
    }
    m.indices = std::move(kept);
    drop_unused_vertices(m);

    if (!had_normals || m.normals.size() != m.positions.size()) {
        unshare_with_flat_normals(m);
        return r;
    }
    std::vector<bool> fixed(m.normals.size(), false);
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t v = m.indices[t + k];
            glm::vec3& nrm = m.normals[v];
            const float len = glm::length(nrm);
            if (fixed[v]) continue;
            if (!finite(nrm) || !(len > 1e-6f)) {
                nrm = face_normal(m.positions[m.indices[t]], m.positions[m.indices[t + 1]],
                                  m.positions[m.indices[t + 2]]);
            } else {
                nrm /= len;
            }
            fixed[v] = true;
        }
    return r;
}

}  // namespace lc
