#include "engine/atlas_charts.h"

#include "engine/atlas_pack.h"
#include "engine/atlas_raster.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace lc::atlas_detail {

// ---------------------------------------------------------------- welding

namespace {

template <class Vec>
bool lexicographic_less(const Vec& a, const Vec& b) {
    for (int i = 0; i < Vec::length(); ++i) {
        if (a[i] < b[i]) return true;
        if (b[i] < a[i]) return false;
    }
    return false;
}

template <class Vec>
std::vector<std::uint32_t> weld_values(const std::vector<Vec>& values) {
    std::vector<std::uint32_t> order(values.size());
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        if (lexicographic_less(values[a], values[b])) return true;
        if (lexicographic_less(values[b], values[a])) return false;
        return a < b;
    });
    std::vector<std::uint32_t> id(values.size());
    std::uint32_t next = 0;
    for (std::size_t i = 0; i < order.size(); ++i) {
        const bool same = i > 0 && !lexicographic_less(values[order[i - 1]], values[order[i]]);
        id[order[i]] = same ? id[order[i - 1]] : next++;
    }
    return id;
}

}  // namespace

std::vector<std::uint32_t> weld_ids(const std::vector<glm::vec3>& positions) { return weld_values(positions); }
std::vector<std::uint32_t> weld_ids(const std::vector<glm::vec2>& uvs) { return weld_values(uvs); }

// ---------------------------------------------------------------- adjacency

std::vector<std::array<int, 3>> manifold_neighbours(const std::vector<std::uint32_t>& indices,
                                                    const std::vector<std::uint32_t>& weld_id) {
    struct DirectedEdge {
        std::uint64_t key;    // (smaller id, larger id)
        std::uint32_t corner; // 3 * triangle + k, edge from corner k to k + 1
        bool forward;         // runs from the smaller id to the larger
    };
    const std::size_t triangles = indices.size() / 3;
    std::vector<DirectedEdge> edges;
    edges.reserve(indices.size());
    for (std::size_t t = 0; t < triangles; ++t)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = weld_id[indices[3 * t + k]];
            const std::uint32_t b = weld_id[indices[3 * t + (k + 1) % 3]];
            if (a == b) continue;  // zero-length edge joins nothing
            const std::uint64_t lo = std::min(a, b), hi = std::max(a, b);
            edges.push_back({(lo << 32) | hi, static_cast<std::uint32_t>(3 * t + k), a < b});
        }
    std::sort(edges.begin(), edges.end(), [](const DirectedEdge& x, const DirectedEdge& y) {
        return x.key != y.key ? x.key < y.key : x.corner < y.corner;
    });

    std::vector<std::array<int, 3>> neighbour(triangles, {kNoNeighbour, kNoNeighbour, kNoNeighbour});
    for (std::size_t i = 0; i < edges.size();) {
        std::size_t j = i + 1;
        while (j < edges.size() && edges[j].key == edges[i].key) ++j;
        // Exactly one u->v and one v->u: a manifold, consistently oriented edge.
        if (j - i == 2 && edges[i].forward != edges[i + 1].forward) {
            const std::uint32_t c0 = edges[i].corner, c1 = edges[i + 1].corner;
            if (c0 / 3 != c1 / 3) {
                neighbour[c0 / 3][c0 % 3] = static_cast<int>(c1 / 3);
                neighbour[c1 / 3][c1 % 3] = static_cast<int>(c0 / 3);
            }
        }
        i = j;
    }
    return neighbour;
}

// ---------------------------------------------------------------- topology

namespace {

void validate_mesh(const Mesh& mesh) {
    if (mesh.indices.size() % 3 != 0)
        throw std::runtime_error("atlas: mesh '" + mesh.name + "' has an index count that is not a multiple of 3");
    for (std::uint32_t i : mesh.indices)
        if (i >= mesh.positions.size())
            throw std::runtime_error("atlas: mesh '" + mesh.name + "' has an index past its vertex count");
    auto per_vertex_or_empty = [&](std::size_t n) { return n == 0 || n == mesh.positions.size(); };
    if (!per_vertex_or_empty(mesh.normals.size()) || !per_vertex_or_empty(mesh.uv0.size()))
        throw std::runtime_error("atlas: mesh '" + mesh.name + "' has normals or uv0 not one per vertex");
    for (const glm::vec3& p : mesh.positions)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw std::runtime_error("atlas: mesh '" + mesh.name + "' has a non-finite position");
}

// Relative to the longest edge squared, so the test does not depend on scale.
constexpr double kDegenerateAreaRatio = 1e-12;

}  // namespace

MeshTopology build_topology(const Mesh& mesh) {
    validate_mesh(mesh);
    const std::size_t triangles = mesh.triangle_count();
    MeshTopology topo;
    topo.normal.assign(triangles, glm::dvec3(0.0));
    topo.area.assign(triangles, 0.0);
    topo.degenerate.assign(triangles, 1);
    for (std::size_t t = 0; t < triangles; ++t) {
        const glm::dvec3 p0(mesh.positions[mesh.indices[3 * t]]);
        const glm::dvec3 p1(mesh.positions[mesh.indices[3 * t + 1]]);
        const glm::dvec3 p2(mesh.positions[mesh.indices[3 * t + 2]]);
        const glm::dvec3 c = glm::cross(p1 - p0, p2 - p0);
        const double twice_area = glm::length(c);
        const double longest2 = std::max({glm::dot(p1 - p0, p1 - p0), glm::dot(p2 - p1, p2 - p1),
                                          glm::dot(p0 - p2, p0 - p2)});
        if (!(twice_area > kDegenerateAreaRatio * longest2) || !(twice_area > 0.0)) continue;
        topo.normal[t] = c / twice_area;
        topo.area[t] = 0.5 * twice_area;
        topo.degenerate[t] = 0;
    }
    topo.neighbour = manifold_neighbours(mesh.indices, weld_ids(mesh.positions));
    return topo;
}

// ---------------------------------------------------------------- frames

namespace {

glm::dvec3 corner_position(const Mesh& mesh, std::uint32_t triangle, int k) {
    return glm::dvec3(mesh.positions[mesh.indices[3 * triangle + k]]);
}

// Orthonormal (t, b) with t x b = n.
void plane_basis(const glm::dvec3& n, glm::dvec3& t, glm::dvec3& b) {
    const glm::dvec3 a = glm::abs(n);
    const glm::dvec3 helper = (a.x <= a.y && a.x <= a.z) ? glm::dvec3(1, 0, 0)
                              : (a.y <= a.z)              ? glm::dvec3(0, 1, 0)
                                                          : glm::dvec3(0, 0, 1);
    t = glm::normalize(glm::cross(helper, n));
    b = glm::cross(n, t);
}

// A plane for a chart with no area (a zero-area triangle): one that contains
// its longest edge, so the triangle flattens to a segment of its true length.
glm::dvec3 normal_of_degenerate(const Mesh& mesh, std::uint32_t triangle) {
    glm::dvec3 longest(0.0);
    for (int k = 0; k < 3; ++k) {
        const glm::dvec3 d = corner_position(mesh, triangle, (k + 1) % 3) - corner_position(mesh, triangle, k);
        if (glm::dot(d, d) > glm::dot(longest, longest)) longest = d;
    }
    if (glm::dot(longest, longest) == 0.0) return glm::dvec3(0, 0, 1);
    glm::dvec3 t, b;
    plane_basis(glm::normalize(longest), t, b);
    return t;  // perpendicular to the edge
}

double cross2(const glm::dvec2& a, const glm::dvec2& b) { return a.x * b.y - a.y * b.x; }

// Andrew's monotone chain; counter-clockwise, collinear points dropped.
std::vector<glm::dvec2> convex_hull(std::vector<glm::dvec2> points) {
    std::sort(points.begin(), points.end(), [](const glm::dvec2& a, const glm::dvec2& b) {
        return a.x != b.x ? a.x < b.x : a.y < b.y;
    });
    points.erase(std::unique(points.begin(), points.end()), points.end());
    if (points.size() < 3) return points;
    std::vector<glm::dvec2> hull(2 * points.size());
    std::size_t k = 0;
    for (const glm::dvec2& p : points) {
        while (k >= 2 && cross2(hull[k - 1] - hull[k - 2], p - hull[k - 2]) <= 0.0) --k;
        hull[k++] = p;
    }
    for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {
        const glm::dvec2& p = points[i];
        while (k >= lower && cross2(hull[k - 1] - hull[k - 2], p - hull[k - 2]) <= 0.0) --k;
        hull[k++] = p;
    }
    hull.resize(k - 1);
    return hull;
}

// Direction (unit) of the u axis of the smallest-area rectangle around the
// hull: one of its edges' directions (the minimum is always flush with one).
glm::dvec2 min_area_rectangle_direction(const std::vector<glm::dvec2>& hull) {
    if (hull.size() < 2) return glm::dvec2(1.0, 0.0);
    if (hull.size() == 2) {
        const glm::dvec2 d = hull[1] - hull[0];
        return glm::length(d) > 0.0 ? glm::normalize(d) : glm::dvec2(1.0, 0.0);
    }
    glm::dvec2 best(1.0, 0.0);
    double best_area = INFINITY;
    for (std::size_t i = 0; i < hull.size(); ++i) {
        const glm::dvec2 d = hull[(i + 1) % hull.size()] - hull[i];
        const double len = glm::length(d);
        if (!(len > 0.0)) continue;
        const glm::dvec2 e = d / len, perp(-e.y, e.x);
        double u0 = INFINITY, u1 = -INFINITY, v0 = INFINITY, v1 = -INFINITY;
        for (const glm::dvec2& p : hull) {
            const double u = glm::dot(p, e), v = glm::dot(p, perp);
            u0 = std::min(u0, u), u1 = std::max(u1, u);
            v0 = std::min(v0, v), v1 = std::max(v1, v);
        }
        const double area = (u1 - u0) * (v1 - v0);
        if (area < best_area) best_area = area, best = e;
    }
    return best;
}

// Places the chart on the plane of its area-weighted normal, rotated to its
// minimum-area bounding rectangle, with the rectangle at [0,w] x [0,h].
Chart fit_chart(int mesh_index, const Mesh& mesh, const MeshTopology& topo, std::vector<std::uint32_t> triangles) {
    Chart chart;
    chart.mesh = mesh_index;
    chart.triangles = std::move(triangles);

    glm::dvec3 sum(0.0);
    for (std::uint32_t t : chart.triangles) sum += topo.normal[t] * topo.area[t];
    const glm::dvec3 n = glm::length(sum) > 0.0 ? glm::normalize(sum)
                                                : normal_of_degenerate(mesh, chart.triangles.front());
    glm::dvec3 t, b;
    plane_basis(n, t, b);

    std::vector<glm::dvec2> points;
    points.reserve(3 * chart.triangles.size());
    for (std::uint32_t tri : chart.triangles)
        for (int k = 0; k < 3; ++k) {
            const glm::dvec3 p = corner_position(mesh, tri, k);
            points.emplace_back(glm::dot(p, t), glm::dot(p, b));
        }
    const glm::dvec2 e = min_area_rectangle_direction(convex_hull(std::move(points)));
    chart.axis_u = e.x * t + e.y * b;
    chart.axis_v = -e.y * t + e.x * b;

    // Origin and extent from the very projection that writes uv1, so every
    // vertex lands inside [0, width] x [0, height] exactly.
    glm::dvec2 lo(INFINITY), hi(-INFINITY);
    for (std::uint32_t tri : chart.triangles)
        for (int k = 0; k < 3; ++k) {
            const glm::dvec2 q = chart.project(mesh.positions[mesh.indices[3 * tri + k]]);
            lo = glm::min(lo, q);
            hi = glm::max(hi, q);
        }
    chart.origin = lo;
    chart.width = hi.x - lo.x;
    chart.height = hi.y - lo.y;
    return chart;
}

// Projected area below this fraction of the true area counts as degenerate
// (the triangle stands nearly edge-on to the chart plane).
constexpr double kMinProjectedAreaRatio = 1e-3;

std::vector<std::uint32_t> unflattenable_triangles(const Mesh& mesh, const MeshTopology& topo, const Chart& chart) {
    std::vector<std::uint32_t> bad;
    for (std::uint32_t tri : chart.triangles) {
        const glm::dvec2 a = chart.project(mesh.positions[mesh.indices[3 * tri]]);
        const glm::dvec2 b = chart.project(mesh.positions[mesh.indices[3 * tri + 1]]);
        const glm::dvec2 c = chart.project(mesh.positions[mesh.indices[3 * tri + 2]]);
        const double projected = 0.5 * cross2(b - a, c - a);
        if (topo.degenerate[tri] || !(projected > kMinProjectedAreaRatio * topo.area[tri])) bad.push_back(tri);
    }
    return bad;
}

// Bounding box in a fixed 2D frame, grown vertex by vertex during growth.
struct Extent2 {
    glm::dvec2 lo{INFINITY}, hi{-INFINITY};
    void add(const glm::dvec2& p) { lo = glm::min(lo, p), hi = glm::max(hi, p); }
    bool within(double limit) const { return hi.x - lo.x < limit && hi.y - lo.y < limit; }
};

// Largest check grid (cells); bigger charts are checked at a coarser density.
constexpr double kMaxCheckCells = 4.0 * 1024 * 1024;

class ChartFlattener {
public:
    ChartFlattener(int mesh_index, const Mesh& mesh, const MeshTopology& topo, const ChartLimits& limits)
        : mesh_index_(mesh_index), mesh_(mesh), topo_(topo), limits_(limits), stamp_(topo.area.size(), 0) {}

    // Flattens a connected group, splitting it until every part flattens
    // without flips or self overlap; appends the parts to `out`.
    void flatten(std::vector<std::uint32_t> group, std::vector<Chart>& out) {
        std::vector<std::vector<std::uint32_t>> pending;
        pending.push_back(std::move(group));
        for (std::size_t next = 0; next < pending.size(); ++next) {
            Chart chart = fit_chart(mesh_index_, mesh_, topo_, std::move(pending[next]));
            if (chart.triangles.size() == 1) {
                out.push_back(std::move(chart));
                continue;
            }
            const std::vector<std::uint32_t> bad = unflattenable_triangles(mesh_, topo_, chart);
            if (!bad.empty()) {
                for (std::uint32_t t : bad) pending.push_back({t});
                for (auto& part : connected_parts(without(chart.triangles, bad))) pending.push_back(std::move(part));
                continue;
            }
            if (overlaps_itself(chart)) {
                for (auto& half : halves(chart.triangles)) pending.push_back(std::move(half));
                continue;
            }
            out.push_back(std::move(chart));
        }
    }

    // Halves of a chart's growth order, each split into connected parts.
    std::vector<std::vector<std::uint32_t>> halves(const std::vector<std::uint32_t>& triangles) {
        const auto mid = triangles.begin() + static_cast<std::ptrdiff_t>(triangles.size() / 2);
        std::vector<std::vector<std::uint32_t>> parts = connected_parts({triangles.begin(), mid});
        for (auto& part : connected_parts({mid, triangles.end()})) parts.push_back(std::move(part));
        return parts;
    }

private:
    std::vector<std::uint32_t> without(const std::vector<std::uint32_t>& triangles,
                                       const std::vector<std::uint32_t>& removed) {
        const int mark = fresh_stamp();
        for (std::uint32_t t : removed) stamp_[t] = mark;
        std::vector<std::uint32_t> kept;
        for (std::uint32_t t : triangles)
            if (stamp_[t] != mark) kept.push_back(t);
        return kept;
    }

    // Connected components of `triangles` through edges inside the set, each
    // in breadth-first order from its first triangle.
    std::vector<std::vector<std::uint32_t>> connected_parts(const std::vector<std::uint32_t>& triangles) {
        const int member = fresh_stamp(), visited = fresh_stamp();
        for (std::uint32_t t : triangles) stamp_[t] = member;
        std::vector<std::vector<std::uint32_t>> parts;
        for (std::uint32_t seed : triangles) {
            if (stamp_[seed] != member) continue;
            std::vector<std::uint32_t> part{seed};
            stamp_[seed] = visited;
            for (std::size_t head = 0; head < part.size(); ++head)
                for (int nb : topo_.neighbour[part[head]])
                    if (nb != kNoNeighbour && stamp_[nb] == member) {
                        stamp_[nb] = visited;
                        part.push_back(static_cast<std::uint32_t>(nb));
                    }
            parts.push_back(std::move(part));
        }
        return parts;
    }

    // True when two of the chart's triangles cover one texel centre of its
    // core at the check density: the flattened chart folds over itself. The
    // core and centring are the packer's, so at the final density this sees
    // exactly the texel centres the atlas will have.
    bool overlaps_itself(const Chart& chart) {
        const double longest = std::max(chart.width, chart.height);
        if (!(longest > 0.0)) return false;
        double density = std::max(limits_.check_density, limits_.min_check_cells_across / longest);
        const double cells = (chart.width * density + 2.0) * (chart.height * density + 2.0);
        if (cells > kMaxCheckCells) density *= std::sqrt(kMaxCheckCells / cells);
        const int w = core_texels(chart.width, density), h = core_texels(chart.height, density);
        grid_.assign(static_cast<std::size_t>(w) * h, 0);
        bool overlap = false;
        for (std::uint32_t tri : chart.triangles) {
            Tri2 t;
            for (int k = 0; k < 3; ++k)
                t[k] = chart.in_core(mesh_.positions[mesh_.indices[3 * tri + k]], density, w, h);
            for_each_covered_centre(t, w, h, [&](int x, int y) {
                std::uint8_t& cell = grid_[static_cast<std::size_t>(y) * w + x];
                overlap |= cell != 0;
                cell = 1;
            });
            if (overlap) return true;
        }
        return false;
    }

    int fresh_stamp() { return ++last_stamp_; }

    int mesh_index_;
    const Mesh& mesh_;
    const MeshTopology& topo_;
    ChartLimits limits_;
    std::vector<int> stamp_;
    int last_stamp_ = 0;
    std::vector<std::uint8_t> grid_;
};

// Breadth-first growth from seeds in triangle order. A neighbour joins while
// its normal stays within the angle limit of both the seed's normal and the
// chart's area-weighted normal, and the chart's extent (measured in the seed's
// plane) stays within the limit.
std::vector<std::vector<std::uint32_t>> grow_groups(const Mesh& mesh, const MeshTopology& topo,
                                                    const ChartLimits& limits) {
    const std::size_t triangles = topo.area.size();
    std::vector<std::uint8_t> taken(triangles, 0);
    std::vector<std::vector<std::uint32_t>> groups;
    for (std::uint32_t seed = 0; seed < triangles; ++seed) {
        if (taken[seed]) continue;
        taken[seed] = 1;
        std::vector<std::uint32_t> group{seed};
        if (topo.degenerate[seed]) {
            groups.push_back(std::move(group));
            continue;
        }
        const glm::dvec3 seed_normal = topo.normal[seed];
        glm::dvec3 t, b;
        plane_basis(seed_normal, t, b);
        auto in_seed_plane = [&](const glm::dvec3& p) { return glm::dvec2(glm::dot(p, t), glm::dot(p, b)); };
        Extent2 extent;
        for (int k = 0; k < 3; ++k) extent.add(in_seed_plane(corner_position(mesh, seed, k)));
        glm::dvec3 normal_sum = seed_normal * topo.area[seed];

        for (std::size_t head = 0; head < group.size(); ++head) {
            for (int nb : topo.neighbour[group[head]]) {
                if (nb == kNoNeighbour || taken[nb] || topo.degenerate[nb]) continue;
                const glm::dvec3& n = topo.normal[nb];
                if (glm::dot(n, seed_normal) < limits.cos_max_angle) continue;
                if (glm::dot(n, glm::normalize(normal_sum)) < limits.cos_max_angle) continue;
                Extent2 grown = extent;
                for (int k = 0; k < 3; ++k)
                    grown.add(in_seed_plane(corner_position(mesh, static_cast<std::uint32_t>(nb), k)));
                if (!grown.within(limits.max_extent)) continue;
                extent = grown;
                normal_sum += n * topo.area[nb];
                taken[nb] = 1;
                group.push_back(static_cast<std::uint32_t>(nb));
            }
        }
        groups.push_back(std::move(group));
    }
    return groups;
}

// ---------------------------------------------------------------- merging

// What merging needs to know of a group without walking its triangles.
struct GroupSummary {
    glm::dvec3 normal_sum{0.0};  // area weighted
    double half_angle = 0.0;     // radians; no member normal is further from the mean
    glm::dvec3 lo{INFINITY}, hi{-INFINITY};  // world bounding box
    bool alive = true;

    glm::dvec3 axis() const { return glm::length(normal_sum) > 0.0 ? glm::normalize(normal_sum) : glm::dvec3(0.0); }
    double longest_side() const { return std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z}); }
};

double angle_between(const glm::dvec3& a, const glm::dvec3& b) {
    return std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0));
}

// Exact half angle of a group around `axis` (degenerate members have no normal).
double exact_half_angle(const MeshTopology& topo, const std::vector<std::uint32_t>& triangles, const glm::dvec3& axis) {
    double smallest_dot = 1.0;
    for (std::uint32_t t : triangles)
        if (!topo.degenerate[t]) smallest_dot = std::min(smallest_dot, glm::dot(topo.normal[t], axis));
    return std::acos(std::clamp(smallest_dot, -1.0, 1.0));
}

GroupSummary summarize(const Mesh& mesh, const MeshTopology& topo, const std::vector<std::uint32_t>& triangles) {
    GroupSummary g;
    for (std::uint32_t t : triangles) {
        g.normal_sum += topo.normal[t] * topo.area[t];
        for (int k = 0; k < 3; ++k) {
            const glm::dvec3 p = corner_position(mesh, t, k);
            g.lo = glm::min(g.lo, p);
            g.hi = glm::max(g.hi, p);
        }
    }
    g.half_angle = exact_half_angle(topo, triangles, g.axis());
    return g;
}

// Groups larger than this keep a bound on their half angle instead of
// recomputing it after every merge.
constexpr std::size_t kExactHalfAngleLimit = 512;

// Merges each small group (smallest first) into the neighbour it shares the
// longest boundary with, when the merged group's normals stay within the merge
// angle and its extent within the chart limit. Groups keep breadth-first order.
void merge_small_groups(const Mesh& mesh, const MeshTopology& topo, const ChartLimits& limits,
                        std::vector<std::vector<std::uint32_t>>& groups) {
    if (!(limits.small_extent > 0.0)) return;
    const double max_merge_angle = std::acos(std::clamp(limits.cos_merge_angle, -1.0, 1.0));
    std::vector<int> group_of(topo.area.size());
    std::vector<GroupSummary> summary(groups.size());
    std::vector<double> area(groups.size(), 0.0);
    for (std::size_t g = 0; g < groups.size(); ++g) {
        for (std::uint32_t t : groups[g]) group_of[t] = static_cast<int>(g), area[g] += topo.area[t];
        summary[g] = summarize(mesh, topo, groups[g]);
    }
    std::vector<std::size_t> order;
    for (std::size_t g = 0; g < groups.size(); ++g)
        if (summary[g].longest_side() < limits.small_extent && !topo.degenerate[groups[g].front()]) order.push_back(g);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return area[a] < area[b]; });

    std::vector<std::pair<int, double>> boundary;  // (neighbour group, shared edge length)
    for (std::size_t g : order) {
        if (!summary[g].alive || !(summary[g].longest_side() < limits.small_extent)) continue;
        boundary.clear();
        for (std::uint32_t t : groups[g])
            for (int k = 0; k < 3; ++k) {
                const int nb = topo.neighbour[t][k];
                if (nb == kNoNeighbour || group_of[nb] == static_cast<int>(g) || topo.degenerate[nb]) continue;
                const double length = glm::length(corner_position(mesh, t, (k + 1) % 3) - corner_position(mesh, t, k));
                auto it = std::find_if(boundary.begin(), boundary.end(),
                                       [&](const auto& b) { return b.first == group_of[nb]; });
                if (it == boundary.end()) boundary.emplace_back(group_of[nb], length);
                else it->second += length;
            }
        std::stable_sort(boundary.begin(), boundary.end(), [](auto& a, auto& b) {
            return a.second != b.second ? a.second > b.second : a.first < b.first;
        });
        for (const auto& [h, length] : boundary) {
            const GroupSummary& a = summary[g];
            const GroupSummary& b = summary[h];
            GroupSummary merged;
            merged.normal_sum = a.normal_sum + b.normal_sum;
            merged.lo = glm::min(a.lo, b.lo);
            merged.hi = glm::max(a.hi, b.hi);
            if (merged.longest_side() > limits.max_extent) continue;
            const glm::dvec3 axis = merged.axis();
            if (axis == glm::dvec3(0.0)) continue;
            if (groups[g].size() + groups[h].size() <= kExactHalfAngleLimit)
                merged.half_angle =
                    std::max(exact_half_angle(topo, groups[g], axis), exact_half_angle(topo, groups[h], axis));
            else
                merged.half_angle = std::max(a.half_angle + angle_between(a.axis(), axis),
                                             b.half_angle + angle_between(b.axis(), axis));
            if (merged.half_angle > max_merge_angle) continue;
            for (std::uint32_t t : groups[g]) group_of[t] = h;
            groups[h].insert(groups[h].end(), groups[g].begin(), groups[g].end());
            groups[g].clear();
            summary[h] = merged;
            summary[g].alive = false;
            break;
        }
    }
    std::erase_if(groups, [](const std::vector<std::uint32_t>& g) { return g.empty(); });
}

}  // namespace

std::vector<Chart> build_mesh_charts(int mesh_index, const Mesh& mesh, const MeshTopology& topology,
                                     const ChartLimits& limits) {
    std::vector<Chart> charts;
    ChartFlattener flattener(mesh_index, mesh, topology, limits);
    std::vector<std::vector<std::uint32_t>> groups = grow_groups(mesh, topology, limits);
    merge_small_groups(mesh, topology, limits, groups);
    for (auto& group : groups) flattener.flatten(std::move(group), charts);
    return charts;
}

std::vector<Chart> split_chart(const Mesh& mesh, const MeshTopology& topology, const Chart& chart,
                               const ChartLimits& limits) {
    std::vector<Chart> charts;
    ChartFlattener flattener(chart.mesh, mesh, topology, limits);
    if (chart.triangles.size() < 2) {
        flattener.flatten(chart.triangles, charts);
        return charts;
    }
    for (auto& half : flattener.halves(chart.triangles)) flattener.flatten(std::move(half), charts);
    return charts;
}

}  // namespace lc::atlas_detail
