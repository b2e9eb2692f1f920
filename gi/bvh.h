// A triangle bounding-volume hierarchy for the GPU path tracer: built on the
// CPU with the surface area heuristic (binned), flattened depth-first so a
// node's first child follows it and only the second child's index is stored.
// The layout is what shaders/gi/bvh_trace.glsl reads (two vec4 per node).
#pragma once

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace lc {

struct BvhNode {
    glm::vec3 lo{0.0f};
    std::uint32_t second_or_first = 0;   // inner: index of the second child; leaf: first triangle
    glm::vec3 hi{0.0f};
    std::uint32_t count = 0;             // 0 = inner node; else triangles in the leaf
};
static_assert(sizeof(BvhNode) == 32, "BvhNode is two vec4 on the GPU");

struct Bvh {
    std::vector<BvhNode> nodes;          // nodes[0] is the root (absent for no triangles)
    std::vector<std::uint32_t> order;    // leaf triangle slots -> input triangle index
    int depth = 0;                       // longest root-to-leaf path (the traversal stack needs depth + 1)
};

struct BvhBuildOptions {
    int max_leaf = 4;    // triangles per leaf at most (unless they cannot be split)
    int bins = 16;       // SAH buckets per axis
};

// Builds over triangles given by their three corners (3 * n points). Degenerate
// triangles are kept (their boxes are points); non-finite corners make the
// triangle's box empty, so no ray finds it.
Bvh build_bvh(const std::vector<glm::vec3>& corners, const BvhBuildOptions& options = {});

}  // namespace lc
