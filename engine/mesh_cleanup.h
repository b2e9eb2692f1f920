// Makes a freshly read triangle mesh safe for every pass: drops triangles that
// are degenerate or touch a non-finite vertex, and gives every vertex a unit
// normal (flat normals where the source had none, as glTF prescribes).
#pragma once

#include "engine/scene.h"

#include <cstddef>

namespace lc {

struct CleanupResult {
    std::size_t degenerate = 0;   // zero-area, repeated index or zero-length edge
    std::size_t non_finite = 0;   // a vertex with NaN/Inf position
};

// True when the triangle has (numerically) zero area relative to its size.
bool is_degenerate_triangle(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c);

// `had_normals` false: normals are ignored and flat normals generated (which
// unshares the vertices). Bad normals (non-finite, zero) are replaced by the
// face normal of the first triangle that uses the vertex.
CleanupResult cleanup_mesh(Mesh& mesh, bool had_normals);

}  // namespace lc
