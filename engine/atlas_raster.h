// Texel-space rasterization shared by the atlas generator, its validity check
// and its statistics: the conservative footprint of a triangle (every texel its
// area touches) and exact texel-centre coverage.
#pragma once

#include "engine/atlas.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace lc::atlas_detail {

// A triangle in texel units (uv * resolution).
using Tri2 = std::array<glm::dvec2, 3>;

// The texel squares of the footprint test are shrunk by this much, so a vertex
// that float round-off puts a hair past a texel edge does not pull in the
// neighbouring texel.
inline constexpr double kFootprintEpsilon = 1e-3;

namespace raster_internal {

inline int clamp_to_grid(double v, int size) {
    if (!(v > 0.0)) return 0;  // also catches NaN
    if (v >= static_cast<double>(size - 1)) return size - 1;
    return static_cast<int>(v);
}

inline bool is_finite(const Tri2& t) {
    for (const glm::dvec2& p : t)
        if (!std::isfinite(p.x) || !std::isfinite(p.y)) return false;
    return true;
}

}  // namespace raster_internal

// Calls visit(x, y) for every texel of a width x height grid whose square,
// shrunk by `shrink` on each side (grown when negative), overlaps the triangle
// (separating-axis test). A triangle that touches no texel that way (a sliver
// or point lying on a texel edge, or one outside the grid) gets the texel
// holding its centroid, so every footprint is non-empty.
template <class Visit>
void for_each_footprint_texel(const Tri2& t, int width, int height, Visit&& visit,
                              double shrink = kFootprintEpsilon) {
    using namespace raster_internal;
    if (!is_finite(t)) return;
    const double e = shrink;
    const double min_x = std::min({t[0].x, t[1].x, t[2].x});
    const double max_x = std::max({t[0].x, t[1].x, t[2].x});
    const double min_y = std::min({t[0].y, t[1].y, t[2].y});
    const double max_y = std::max({t[0].y, t[1].y, t[2].y});

    // Edge normals and the triangle's extent along each.
    std::array<glm::dvec2, 3> normal;
    std::array<double, 3> lo, hi;
    for (int k = 0; k < 3; ++k) {
        const glm::dvec2 d = t[(k + 1) % 3] - t[k];
        normal[k] = glm::dvec2(-d.y, d.x);
        const double a = glm::dot(normal[k], t[0]);
        const double b = glm::dot(normal[k], t[1]);
        const double c = glm::dot(normal[k], t[2]);
        lo[k] = std::min({a, b, c});
        hi[k] = std::max({a, b, c});
    }

    bool any = false;
    // Texel x covers [x + e, x + 1 - e]; it meets the bounding box when
    // minx - 1 + e <= x <= maxx - e.
    const double fx0 = std::ceil(min_x - 1.0 + e), fx1 = std::floor(max_x - e);
    const double fy0 = std::ceil(min_y - 1.0 + e), fy1 = std::floor(max_y - e);
    if (fx1 >= 0.0 && fy1 >= 0.0 && fx0 <= width - 1 && fy0 <= height - 1 && fx0 <= fx1 && fy0 <= fy1) {
        const int x0 = clamp_to_grid(fx0, width), x1 = clamp_to_grid(fx1, width);
        const int y0 = clamp_to_grid(fy0, height), y1 = clamp_to_grid(fy1, height);
        const double half = 0.5 - e;
        for (int y = y0; y <= y1; ++y) {
            for (int x = x0; x <= x1; ++x) {
                const glm::dvec2 centre(x + 0.5, y + 0.5);
                bool separated = false;
                for (int k = 0; k < 3 && !separated; ++k) {
                    const double c = glm::dot(normal[k], centre);
                    const double r = (std::abs(normal[k].x) + std::abs(normal[k].y)) * half;
                    separated = c + r < lo[k] || c - r > hi[k];
                }
                if (separated) continue;
                visit(x, y);
                any = true;
            }
        }
    }
    if (!any) {
        const glm::dvec2 c = (t[0] + t[1] + t[2]) / 3.0;
        visit(clamp_to_grid(std::floor(c.x), width), clamp_to_grid(std::floor(c.y), height));
    }
}

// Exact texel-centre coverage: vertices are snapped to 1/256 texel and edge
// functions are evaluated in integers, with a tie rule for centres exactly on
// an edge, so two triangles sharing an edge never both cover a centre on it.
namespace raster_internal {

inline constexpr std::int64_t kSubTexel = 256;
inline constexpr double kMaxTexelCoordinate = 1 << 24;  // keeps products in int64

struct FixedPoint {
    std::int64_t x, y;
};

inline FixedPoint to_fixed(const glm::dvec2& p) {
    return {static_cast<std::int64_t>(std::llround(p.x * kSubTexel)),
            static_cast<std::int64_t>(std::llround(p.y * kSubTexel))};
}

inline std::int64_t orient(FixedPoint a, FixedPoint b, FixedPoint p) {
    return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
}

// A centre on edge a->b counts as inside when nudging it by (1, tiny) moves it
// inside; the same nudge for every edge makes the rule exact at vertices too.
inline bool owns_edge_points(FixedPoint a, FixedPoint b) {
    const std::int64_t dx = b.x - a.x, dy = b.y - a.y;
    return dy < 0 || (dy == 0 && dx > 0);
}

inline bool covers(std::int64_t w, bool owns) { return w > 0 || (w == 0 && owns); }

}  // namespace raster_internal

// Calls visit(x, y) for every texel of a width x height grid whose centre the
// triangle covers. Zero-area triangles cover nothing.
template <class Visit>
void for_each_covered_centre(const Tri2& t, int width, int height, Visit&& visit) {
    using namespace raster_internal;
    if (!is_finite(t)) return;
    for (const glm::dvec2& p : t)
        if (std::abs(p.x) > kMaxTexelCoordinate || std::abs(p.y) > kMaxTexelCoordinate) return;
    FixedPoint a = to_fixed(t[0]), b = to_fixed(t[1]), c = to_fixed(t[2]);
    const std::int64_t area = orient(a, b, c);
    if (area == 0) return;
    if (area < 0) std::swap(b, c);
    const bool own_ab = owns_edge_points(a, b), own_bc = owns_edge_points(b, c),
               own_ca = owns_edge_points(c, a);

    const std::int64_t min_x = std::min({a.x, b.x, c.x}), max_x = std::max({a.x, b.x, c.x});
    const std::int64_t min_y = std::min({a.y, b.y, c.y}), max_y = std::max({a.y, b.y, c.y});
    // Centre of texel i is at i * S + S / 2.
    auto first_texel = [](std::int64_t v) {
        const std::int64_t s = kSubTexel, num = v - s / 2;
        return num <= 0 ? -((-num) / s) : (num + s - 1) / s;  // ceil(num / s)
    };
    auto last_texel = [](std::int64_t v) {
        const std::int64_t s = kSubTexel, num = v - s / 2;
        return num >= 0 ? num / s : -((-num + s - 1) / s);  // floor(num / s)
    };
    const std::int64_t x0 = std::max<std::int64_t>(0, first_texel(min_x));
    const std::int64_t x1 = std::min<std::int64_t>(width - 1, last_texel(max_x));
    const std::int64_t y0 = std::max<std::int64_t>(0, first_texel(min_y));
    const std::int64_t y1 = std::min<std::int64_t>(height - 1, last_texel(max_y));
    for (std::int64_t y = y0; y <= y1; ++y) {
        for (std::int64_t x = x0; x <= x1; ++x) {
            const FixedPoint p{x * kSubTexel + kSubTexel / 2, y * kSubTexel + kSubTexel / 2};
            if (covers(orient(a, b, p), own_ab) && covers(orient(b, c, p), own_bc) &&
                covers(orient(c, a, p), own_ca))
                visit(static_cast<int>(x), static_cast<int>(y));
        }
    }
}

// The triangle's uv1 corners in texel units.
Tri2 texel_triangle(const Mesh& mesh, std::size_t triangle, int resolution);

// Statistics of the scene's uv1 layout given the chart of every triangle
// (chart_of_triangle[mesh][triangle], ids in [0, chart_count)). Fills every
// field but generated, texels_per_meter and seconds.
AtlasStats measure_layout(const Scene& scene, const std::vector<std::vector<int>>& chart_of_triangle,
                          int chart_count, int resolution, int padding);

}  // namespace lc::atlas_detail
