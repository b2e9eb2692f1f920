#include "engine/atlas_raster.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace lc::atlas_detail {

Tri2 texel_triangle(const Mesh& mesh, std::size_t triangle, int resolution) {
    Tri2 t;
    for (int k = 0; k < 3; ++k) {
        const glm::vec2 uv = mesh.uv1[mesh.indices[3 * triangle + k]];
        t[k] = glm::dvec2(uv) * static_cast<double>(resolution);
    }
    return t;
}

namespace {

constexpr int kNoChart = -1;

// Per texel: the first chart whose footprint covers it, and whether a second
// chart covers it too.
struct FootprintGrid {
    int size = 0;
    std::vector<int> owner;
    std::vector<std::uint8_t> shared;

    explicit FootprintGrid(int n)
        : size(n), owner(static_cast<std::size_t>(n) * n, kNoChart), shared(owner.size(), 0) {}

    int at(int x, int y) const { return owner[static_cast<std::size_t>(y) * size + x]; }
};

FootprintGrid rasterize_footprints(const Scene& scene,
                                   const std::vector<std::vector<int>>& chart_of_triangle,
                                   int resolution) {
    FootprintGrid grid(resolution);
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& mesh = scene.meshes[m];
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
            const int chart = chart_of_triangle[m][t];
            for_each_footprint_texel(texel_triangle(mesh, t, resolution), resolution, resolution,
                                     [&](int x, int y) {
                                         const std::size_t i = static_cast<std::size_t>(y) * resolution + x;
                                         if (grid.owner[i] == kNoChart)
                                             grid.owner[i] = chart;
                                         else if (grid.owner[i] != chart)
                                             grid.shared[i] = 1;
                                     });
        }
    }
    return grid;
}

// A texel all of whose 8 neighbours belong to its own chart cannot be the
// closest point to another chart (a neighbour is one step closer), so only
// texels on a chart's rim need the neighbourhood search.
bool is_rim_texel(const FootprintGrid& grid, int x, int y) {
    const int own = grid.at(x, y);
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= grid.size || ny >= grid.size) continue;
            if (grid.at(nx, ny) != own) return true;
        }
    return false;
}

// Smallest Chebyshev distance from (x, y) to a texel of another chart, looking
// no further than max_distance; returns max_distance + 1 when none is that close.
int distance_to_other_chart(const FootprintGrid& grid, int x, int y, int max_distance) {
    const int own = grid.at(x, y);
    for (int r = 1; r <= max_distance; ++r) {
        const int x0 = std::max(0, x - r), x1 = std::min(grid.size - 1, x + r);
        const int y0 = std::max(0, y - r), y1 = std::min(grid.size - 1, y + r);
        auto other = [&](int px, int py) {
            const int o = grid.at(px, py);
            return o != kNoChart && o != own;
        };
        for (int px = x0; px <= x1; ++px)
            if ((y - r >= 0 && other(px, y - r)) || (y + r < grid.size && other(px, y + r))) return r;
        for (int py = y0; py <= y1; ++py)
            if ((x - r >= 0 && other(x - r, py)) || (x + r < grid.size && other(x + r, py))) return r;
    }
    return max_distance + 1;
}

}  // namespace

AtlasStats measure_layout(const Scene& scene, const std::vector<std::vector<int>>& chart_of_triangle,
                          int chart_count, int resolution, int padding) {
    AtlasStats stats;
    stats.resolution = resolution;
    stats.charts = chart_count;
    stats.triangles = scene.triangle_count();

    const FootprintGrid grid = rasterize_footprints(scene, chart_of_triangle, resolution);
    std::size_t covered = 0;
    for (std::size_t i = 0; i < grid.owner.size(); ++i) {
        covered += grid.owner[i] != kNoChart;
        stats.overlapping_texels += grid.shared[i];
    }
    stats.utilization = static_cast<double>(covered) / (static_cast<double>(resolution) * resolution);

    // Gap in free texels = Chebyshev distance - 1; capped as atlas.h documents.
    const int cap = 2 * std::max(padding, 0) + 1;
    int best_distance = cap + 1;
    for (int y = 0; y < resolution && best_distance > 1; ++y)
        for (int x = 0; x < resolution && best_distance > 1; ++x) {
            if (grid.at(x, y) == kNoChart || !is_rim_texel(grid, x, y)) continue;
            best_distance = std::min(best_distance, distance_to_other_chart(grid, x, y, best_distance - 1));
        }
    stats.min_padding_texels = stats.overlapping_texels > 0 ? 0 : best_distance - 1;
    return stats;
}

}  // namespace lc::atlas_detail
