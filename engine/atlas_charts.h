// Chart building for the lightmap atlas: groups connected, nearly coplanar
// triangles of one mesh into charts and flattens each onto its plane.
#pragma once

#include "engine/scene.h"

#include <glm/glm.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace lc::atlas_detail {

constexpr int kNoNeighbour = -1;

// Per-triangle geometry and edge adjacency of one mesh.
struct MeshTopology {
    std::vector<glm::dvec3> normal;  // unit geometric normal (index winding); zero when degenerate
    std::vector<double> area;        // world-space area
    std::vector<std::uint8_t> degenerate;
    // neighbour[t][k]: the triangle across edge (corner k -> corner k+1), or
    // kNoNeighbour unless that edge is manifold and consistently oriented.
    std::vector<std::array<int, 3>> neighbour;
};

// Weld id per vertex: vertices with equal values share an id (ids follow the
// sorted order of the values, so they are deterministic). Values must not be NaN.
std::vector<std::uint32_t> weld_ids(const std::vector<glm::vec3>& positions);
std::vector<std::uint32_t> weld_ids(const std::vector<glm::vec2>& uvs);

// neighbour[t][k] as MeshTopology documents, for indices over welded ids: edge
// u->v of one triangle is linked to v->u of another only when no other
// triangle uses that edge in either direction.
std::vector<std::array<int, 3>> manifold_neighbours(const std::vector<std::uint32_t>& indices,
                                                    const std::vector<std::uint32_t>& weld_id);

// Throws std::runtime_error for out-of-range indices or non-finite positions.
MeshTopology build_topology(const Mesh& mesh);

// One chart: triangles of one mesh flattened together. The frame maps a world
// position p to chart coordinates (dot(p, axis_u), dot(p, axis_v)) - origin, in
// metres, inside [0, width] x [0, height]; axis_u x axis_v points along the
// chart's normal, so unflipped triangles keep their winding.
struct Chart {
    int mesh = 0;
    std::vector<std::uint32_t> triangles;  // in growth (BFS) order
    glm::dvec3 axis_u{1.0, 0.0, 0.0};
    glm::dvec3 axis_v{0.0, 1.0, 0.0};
    glm::dvec2 origin{0.0};
    double width = 0.0;
    double height = 0.0;

    glm::dvec2 project(const glm::vec3& p) const {
        const glm::dvec3 q(p);
        return glm::dvec2(glm::dot(q, axis_u), glm::dot(q, axis_v)) - origin;
    }

    // p in texels of a core_w x core_h core at `density`, the chart centred in
    // the core (the packer's layout; the margin keeps the footprint inside).
    glm::dvec2 in_core(const glm::vec3& p, double density, int core_w, int core_h) const {
        return project(p) * density + 0.5 * (glm::dvec2(core_w, core_h) - glm::dvec2(width, height) * density);
    }
};

struct ChartLimits {
    double cos_max_angle = 0.766;  // cos(max_chart_angle_deg)
    double max_extent = 1e30;      // metres, longest side of the chart
    // The self-overlap check samples texel centres of the chart's core (as
    // the packer will centre it) at this density, and on at least
    // min_check_cells_across cells along the chart's longest side.
    double check_density = 1.0;
    double min_check_cells_across = 8.0;
    // Charts whose longest side is below small_extent (metres) merge into a
    // neighbour while every normal stays within acos(cos_merge_angle) of the
    // merged chart's normal: at a few texels a chart costs more padding than
    // surface, so fewer, bent charts pack far better.
    double small_extent = 0.0;
    double cos_merge_angle = 0.259;
};

// Grows charts of mesh `mesh_index` (seeds in triangle order, breadth first),
// merges small charts into neighbours, and flattens them, splitting any chart
// whose projection flips a triangle or overlaps itself. Degenerate triangles
// get single-triangle charts.
std::vector<Chart> build_mesh_charts(int mesh_index, const Mesh& mesh, const MeshTopology& topology,
                                     const ChartLimits& limits);

// Splits a chart in two connected-or-smaller parts (first half of its growth
// order, the rest) and flattens them; used when a chart turns out to overlap
// itself at the final density.
std::vector<Chart> split_chart(const Mesh& mesh, const MeshTopology& topology, const Chart& chart,
                               const ChartLimits& limits);

}  // namespace lc::atlas_detail
