// Binned SAH build (Wald 2007): at each node, the centroids' extent along
// each axis is cut into buckets and the cheapest bucket boundary by
// surface-area cost is the split; small or unsplittable nodes become leaves.
#include "gi/bvh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace lc {
namespace {

struct Box {
    glm::vec3 lo{std::numeric_limits<float>::max()};
    glm::vec3 hi{-std::numeric_limits<float>::max()};
    void grow(const Box& b) { lo = glm::min(lo, b.lo); hi = glm::max(hi, b.hi); }
    void grow(glm::vec3 p) { lo = glm::min(lo, p); hi = glm::max(hi, p); }
    bool empty() const { return lo.x > hi.x; }
    float area() const {
        if (empty()) return 0.0f;
        const glm::vec3 d = hi - lo;
        return 2.0f * (d.x * d.y + d.y * d.z + d.z * d.x);
    }
};

struct Builder {
    const BvhBuildOptions& options;
    std::vector<Box> boxes;
    std::vector<glm::vec3> centroids;
    std::vector<std::uint32_t>& order;
    std::vector<BvhNode>& nodes;
    int depth = 0;

    // Builds the node for order[begin, end) at nodes[index] (already pushed).
    void build(std::size_t index, std::size_t begin, std::size_t end, int level) {
        depth = std::max(depth, level);
        Box bounds, centre_bounds;
        for (std::size_t i = begin; i < end; ++i) {
            bounds.grow(boxes[order[i]]);
            centre_bounds.grow(centroids[order[i]]);
        }
        const std::size_t count = end - begin;
        auto make_leaf = [&] {
            BvhNode& n = nodes[index];
            n.lo = bounds.empty() ? glm::vec3(0.0f) : bounds.lo;
            n.hi = bounds.empty() ? glm::vec3(-1.0f) : bounds.hi;   // an empty box: lo > hi, never entered
            n.second_or_first = static_cast<std::uint32_t>(begin);
            n.count = static_cast<std::uint32_t>(count);
        };
        if (count <= std::size_t(options.max_leaf) || centre_bounds.empty()) return make_leaf();

        // Best bucket split over the three axes.
        const int bins = options.bins;
        float best_cost = std::numeric_limits<float>::max();
        int best_axis = -1, best_split = 0;
        const glm::vec3 extent = centre_bounds.hi - centre_bounds.lo;
        for (int axis = 0; axis < 3; ++axis) {
            if (!(extent[axis] > 0.0f)) continue;
            std::vector<Box> bin_box(bins);
            std::vector<std::size_t> bin_count(bins, 0);
            const float scale = bins / extent[axis];
            for (std::size_t i = begin; i < end; ++i) {
                const int b = std::min(bins - 1, int((centroids[order[i]][axis] - centre_bounds.lo[axis]) * scale));
                bin_box[b].grow(boxes[order[i]]);
                ++bin_count[b];
            }
            // Sweep from the right for the right-side areas, then from the left.
            std::vector<float> right_area(bins, 0.0f);
            std::vector<std::size_t> right_count(bins, 0);
            Box acc;
            std::size_t n = 0;
            for (int b = bins - 1; b > 0; --b) {
                acc.grow(bin_box[b]);
                n += bin_count[b];
                right_area[b] = acc.area();
                right_count[b] = n;
            }
            Box left;
            std::size_t left_count = 0;
            for (int b = 1; b < bins; ++b) {
                left.grow(bin_box[b - 1]);
                left_count += bin_count[b - 1];
                if (!left_count || !right_count[b]) continue;
                const float cost = left.area() * float(left_count) + right_area[b] * float(right_count[b]);
                if (cost < best_cost) {
                    best_cost = cost;
                    best_axis = axis;
                    best_split = b;
                }
            }
        }
        // A leaf is cheaper than any split (cost of a leaf: its triangles over its area).
        if (best_axis < 0 || (count <= 16 && best_cost >= bounds.area() * float(count))) return make_leaf();

        const float scale = bins / extent[best_axis];
        const float lo = centre_bounds.lo[best_axis];
        const auto mid_it = std::partition(order.begin() + begin, order.begin() + end, [&](std::uint32_t t) {
            return std::min(bins - 1, int((centroids[t][best_axis] - lo) * scale)) < best_split;
        });
        std::size_t mid = std::size_t(mid_it - order.begin());
        if (mid == begin || mid == end) mid = begin + count / 2;   // cannot happen with counted buckets; be safe

        nodes[index].lo = bounds.lo;
        nodes[index].hi = bounds.hi;
        nodes[index].count = 0;
        const std::size_t first = nodes.size();
        nodes.emplace_back();
        build(first, begin, mid, level + 1);
        const std::size_t second = nodes.size();
        nodes.emplace_back();
        nodes[index].second_or_first = static_cast<std::uint32_t>(second);
        build(second, mid, end, level + 1);
    }
};

}  // namespace

Bvh build_bvh(const std::vector<glm::vec3>& corners, const BvhBuildOptions& options) {
    if (corners.size() % 3) throw std::invalid_argument("build_bvh: corners must come in threes");
    if (options.max_leaf < 1 || options.bins < 2) throw std::invalid_argument("build_bvh: max_leaf >= 1 and bins >= 2");
    Bvh bvh;
    const std::size_t n = corners.size() / 3;
    if (n == 0) return bvh;
    if (n > 0xFFFFFFF0u) throw std::invalid_argument("build_bvh: too many triangles");
    Builder b{options, {}, {}, bvh.order, bvh.nodes};
    b.boxes.resize(n);
    b.centroids.resize(n);
    bvh.order.resize(n);
    for (std::size_t t = 0; t < n; ++t) {
        bvh.order[t] = static_cast<std::uint32_t>(t);
        const glm::vec3 a = corners[3 * t], c1 = corners[3 * t + 1], c2 = corners[3 * t + 2];
        const auto ok = [](glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
        const bool finite = ok(a) && ok(c1) && ok(c2);
        if (finite) {
            b.boxes[t].grow(a);
            b.boxes[t].grow(c1);
            b.boxes[t].grow(c2);
            b.centroids[t] = (a + c1 + c2) / 3.0f;
        } else {
            b.centroids[t] = glm::vec3(0.0f);   // an empty box; grouped anywhere
        }
    }
    bvh.nodes.reserve(2 * n / std::max(1, options.max_leaf) + 1);
    bvh.nodes.emplace_back();
    b.build(0, 0, n, 0);
    bvh.depth = b.depth;
    return bvh;
}

}  // namespace lc
