// Lightmap atlas: charts (atlas_charts), packing (atlas_pack), texel-space
// rasterization and statistics (atlas_raster), tied together here.
#include "engine/atlas.h"

#include "engine/atlas_charts.h"
#include "engine/atlas_pack.h"
#include "engine/atlas_raster.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

namespace lc {

namespace {

using namespace atlas_detail;

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

void report(const AtlasOptions& options, const char* stage, float fraction) {
    if (options.progress) options.progress(stage, fraction);
}

// Measuring keeps a few bytes per texel; beyond this that gets unreasonable.
constexpr int kMaxResolution = 8192;

void validate_layout_arguments(int resolution, int padding) {
    if (resolution < 8)
        throw std::runtime_error("atlas: resolution must be at least 8 texels, got " + std::to_string(resolution));
    if (resolution > kMaxResolution)
        throw std::runtime_error("atlas: resolution must be at most " + std::to_string(kMaxResolution) +
                                 " texels, got " + std::to_string(resolution));
    if (padding < 0)
        throw std::runtime_error("atlas: padding must not be negative, got " + std::to_string(padding));
}

void validate_options(const AtlasOptions& options) {
    validate_layout_arguments(options.resolution, options.padding);
    if (!(options.max_chart_angle_deg > 0.0f && options.max_chart_angle_deg <= 180.0f))
        throw std::runtime_error("atlas: max_chart_angle_deg must be in (0, 180]");
    if (!std::isfinite(options.max_chart_extent))
        throw std::runtime_error("atlas: max_chart_extent must be finite");
}

// ------------------------------------------------------------ generation

// The estimated density fills about this fraction of the atlas with chart
// area; it sets the chart size limit and the self-overlap check's grid.
constexpr double kTargetUtilisation = 0.4;
// Charts shorter than this many texels at the estimated density merge into a
// neighbour while all normals stay within kMergeAngleDeg of the merged normal.
constexpr double kSmallChartTexels = 8.0;
constexpr double kMergeAngleDeg = 85.0;
// Final layouts that still fold over themselves are split and repacked at
// most this often (each round halves the offending charts).
constexpr int kMaxRepackRounds = 24;

double estimated_density(const std::vector<MeshTopology>& topologies, int resolution) {
    double area = 0.0;
    for (const MeshTopology& topo : topologies)
        for (double a : topo.area) area += a;
    if (!(area > 0.0)) return 1.0;
    return std::sqrt(kTargetUtilisation * resolution * resolution / area);
}

ChartLimits chart_limits(const AtlasOptions& options, double density) {
    ChartLimits limits;
    const double radians_per_degree = 3.14159265358979323846 / 180.0;
    limits.cos_max_angle = std::cos(static_cast<double>(options.max_chart_angle_deg) * radians_per_degree);
    limits.small_extent = kSmallChartTexels / density;
    const double merge_angle = std::max(kMergeAngleDeg, static_cast<double>(options.max_chart_angle_deg));
    limits.cos_merge_angle = std::cos(merge_angle * radians_per_degree);
    limits.max_extent = options.max_chart_extent > 0.0f
                            ? static_cast<double>(options.max_chart_extent) * options.resolution / density
                            : std::numeric_limits<double>::infinity();
    // Twice the estimate, so a fold is caught even if packing ends up denser.
    limits.check_density = 2.0 * density;
    return limits;
}

std::vector<glm::dvec2> chart_sizes(const std::vector<Chart>& charts) {
    std::vector<glm::dvec2> sizes;
    sizes.reserve(charts.size());
    for (const Chart& c : charts) sizes.emplace_back(c.width, c.height);
    return sizes;
}

// Atlas uv of a world position on a placed chart.
glm::vec2 atlas_uv(const Chart& chart, const Placement& place, double density, int resolution, const glm::vec3& p) {
    const glm::dvec2 texel = placed_point(place, chart.in_core(p, density, place.core_w, place.core_h));
    return glm::vec2(glm::clamp(texel / static_cast<double>(resolution), 0.0, 1.0));
}

// Footprint masks for the packer, on squares grown by the footprint epsilon:
// then the footprint measured on the final (float) uv1, on shrunk squares,
// stays inside the mask even after rounding.
FootprintFn chart_footprints(const Scene& scene, const std::vector<Chart>& charts) {
    return [&scene, &charts](std::size_t c, double density, int core_w, int core_h, std::vector<std::uint8_t>& cells) {
        const Chart& chart = charts[c];
        const Mesh& mesh = scene.meshes[chart.mesh];
        cells.assign(static_cast<std::size_t>(core_w) * core_h, 0);
        for (std::uint32_t tri : chart.triangles) {
            Tri2 t;
            for (int k = 0; k < 3; ++k)
                t[k] = chart.in_core(mesh.positions[mesh.indices[3 * tri + k]], density, core_w, core_h);
            for_each_footprint_texel(
                t, core_w, core_h, [&](int x, int y) { cells[static_cast<std::size_t>(y) * core_w + x] = 1; },
                -kFootprintEpsilon);
        }
    };
}

// The layout before it is written into the meshes: every triangle's chart and
// its three corners' uv1.
struct CornerLayout {
    std::vector<std::vector<int>> chart_of_triangle;  // [mesh][triangle]
    std::vector<std::vector<glm::vec2>> uv;           // [mesh][3 * triangle + corner]
};

CornerLayout lay_out_corners(const Scene& scene, const std::vector<Chart>& charts, const PackedAtlas& packed,
                             int resolution) {
    CornerLayout layout;
    layout.chart_of_triangle.resize(scene.meshes.size());
    layout.uv.resize(scene.meshes.size());
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        layout.chart_of_triangle[m].assign(scene.meshes[m].triangle_count(), -1);
        layout.uv[m].assign(scene.meshes[m].indices.size(), glm::vec2(0.0f));
    }
    for (std::size_t c = 0; c < charts.size(); ++c) {
        const Chart& chart = charts[c];
        const Mesh& mesh = scene.meshes[chart.mesh];
        for (std::uint32_t tri : chart.triangles) {
            layout.chart_of_triangle[chart.mesh][tri] = static_cast<int>(c);
            for (int k = 0; k < 3; ++k)
                layout.uv[chart.mesh][3 * tri + k] = atlas_uv(chart, packed.placements[c], packed.texels_per_meter,
                                                              resolution, mesh.positions[mesh.indices[3 * tri + k]]);
        }
    }
    return layout;
}

// Charts that cover some texel centre twice in the final layout. Charts never
// share texels by construction, so this finds charts folding over themselves
// at a density the check during chart building did not see.
std::vector<std::size_t> self_overlapping_charts(const CornerLayout& layout, int resolution) {
    std::vector<int> owner(static_cast<std::size_t>(resolution) * resolution, -1);
    std::vector<std::size_t> bad;
    for (std::size_t m = 0; m < layout.uv.size(); ++m) {
        const std::vector<glm::vec2>& uv = layout.uv[m];
        for (std::size_t t = 0; t < layout.chart_of_triangle[m].size(); ++t) {
            const int chart = layout.chart_of_triangle[m][t];
            Tri2 tri;
            for (int k = 0; k < 3; ++k) tri[k] = glm::dvec2(uv[3 * t + k]) * static_cast<double>(resolution);
            for_each_covered_centre(tri, resolution, resolution, [&](int x, int y) {
                int& o = owner[static_cast<std::size_t>(y) * resolution + x];
                if (o >= 0) {
                    bad.push_back(static_cast<std::size_t>(chart));
                    bad.push_back(static_cast<std::size_t>(o));
                }
                o = chart;
            });
        }
    }
    std::sort(bad.begin(), bad.end());
    bad.erase(std::unique(bad.begin(), bad.end()), bad.end());
    return bad;
}

std::vector<Chart> split_charts(const Scene& scene, const std::vector<MeshTopology>& topologies,
                                std::vector<Chart> charts, const std::vector<std::size_t>& bad,
                                const ChartLimits& limits) {
    std::vector<Chart> result;
    std::size_t next_bad = 0;
    for (std::size_t c = 0; c < charts.size(); ++c) {
        if (next_bad < bad.size() && bad[next_bad] == c) {
            ++next_bad;
            const Chart& chart = charts[c];
            for (Chart& part : split_chart(scene.meshes[chart.mesh], topologies[chart.mesh], chart, limits))
                result.push_back(std::move(part));
        } else {
            result.push_back(std::move(charts[c]));
        }
    }
    return result;
}

// Rebuilds the mesh's vertex arrays so each vertex belongs to one chart: a
// vertex used by several charts is duplicated, one copy per chart. Triangle
// order and count stay; indices are rewritten.
void write_chart_vertices(Mesh& mesh, const std::vector<int>& chart_of_triangle, const std::vector<glm::vec2>& uv) {
    const bool has_normals = !mesh.normals.empty(), has_uv0 = !mesh.uv0.empty();
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::vec2> uv0, uv1;
    std::vector<std::uint32_t> indices(mesh.indices.size());
    std::unordered_map<std::uint64_t, std::uint32_t> vertex_of;  // (chart, old vertex) -> new vertex
    vertex_of.reserve(mesh.indices.size());
    for (std::size_t c = 0; c < mesh.indices.size(); ++c) {
        const std::uint32_t old = mesh.indices[c];
        const std::uint64_t key = (static_cast<std::uint64_t>(chart_of_triangle[c / 3]) << 32) | old;
        const auto [it, inserted] = vertex_of.try_emplace(key, static_cast<std::uint32_t>(positions.size()));
        if (inserted) {
            positions.push_back(mesh.positions[old]);
            if (has_normals) normals.push_back(mesh.normals[old]);
            if (has_uv0) uv0.push_back(mesh.uv0[old]);
            uv1.push_back(uv[c]);
        }
        indices[c] = it->second;
    }
    mesh.positions = std::move(positions);
    mesh.normals = std::move(normals);
    mesh.uv0 = std::move(uv0);
    mesh.uv1 = std::move(uv1);
    mesh.indices = std::move(indices);
}

AtlasStats generate_atlas(Scene& scene, const AtlasOptions& options) {
    const int n = options.resolution;
    report(options, "charts", 0.0f);
    std::vector<MeshTopology> topologies;
    topologies.reserve(scene.meshes.size());
    for (const Mesh& mesh : scene.meshes) topologies.push_back(build_topology(mesh));

    const ChartLimits limits = chart_limits(options, estimated_density(topologies, n));
    std::vector<Chart> charts;
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        for (Chart& c : build_mesh_charts(static_cast<int>(m), scene.meshes[m], topologies[m], limits))
            charts.push_back(std::move(c));
        report(options, "charts", static_cast<float>(m + 1) / static_cast<float>(scene.meshes.size()));
    }

    auto pack_progress = [&](float f) { report(options, "pack", f); };
    PackedAtlas packed;
    CornerLayout layout;
    for (int round = 0;; ++round) {
        packed = pack_charts(chart_sizes(charts), chart_footprints(scene, charts), n, options.padding, pack_progress,
                             packed.texels_per_meter);
        layout = lay_out_corners(scene, charts, packed, n);
        const std::vector<std::size_t> bad = self_overlapping_charts(layout, n);
        if (bad.empty() || round == kMaxRepackRounds) break;
        // Split them until they are clean on this density's texel centres.
        ChartLimits final_lattice = limits;
        final_lattice.check_density = packed.texels_per_meter;
        final_lattice.min_check_cells_across = 0.0;
        charts = split_charts(scene, topologies, std::move(charts), bad, final_lattice);
    }

    for (std::size_t m = 0; m < scene.meshes.size(); ++m)
        write_chart_vertices(scene.meshes[m], layout.chart_of_triangle[m], layout.uv[m]);

    report(options, "measure", 0.0f);
    AtlasStats stats =
        measure_layout(scene, layout.chart_of_triangle, static_cast<int>(charts.size()), n, options.padding);
    stats.texels_per_meter = packed.texels_per_meter;
    stats.generated = true;
    report(options, "measure", 1.0f);
    return stats;
}

// ------------------------------------------------------------ measuring

bool uv_in_unit_square(const glm::vec2& uv) {
    return std::isfinite(uv.x) && std::isfinite(uv.y) && uv.x >= 0.0f && uv.x <= 1.0f && uv.y >= 0.0f &&
           uv.y <= 1.0f;
}

bool has_usable_uv1(const Mesh& mesh) {
    if (mesh.uv1.size() != mesh.positions.size() || mesh.indices.size() % 3 != 0) return false;
    for (std::uint32_t i : mesh.indices)
        if (i >= mesh.uv1.size()) return false;
    return true;
}

struct DisjointSets {
    std::vector<std::uint32_t> parent;
    explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
    std::uint32_t find(std::uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    }
    void join(std::uint32_t a, std::uint32_t b) {
        a = find(a), b = find(b);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
};

int uv_winding(const Mesh& mesh, std::size_t t) {
    const glm::dvec2 a(mesh.uv1[mesh.indices[3 * t]]), b(mesh.uv1[mesh.indices[3 * t + 1]]),
        c(mesh.uv1[mesh.indices[3 * t + 2]]);
    const double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    return (area > 0.0) - (area < 0.0);
}

// Charts of an existing uv1 layout, numbered from first_chart: triangles of one
// mesh are in one chart when connected through shared uv1 edges. An edge is
// shared when its two uv1 endpoints are equal values (not just equal indices)
// and it is manifold and consistently oriented (one u->v, one v->u), and the
// two triangles wind the same way in uv1 (or one has no uv area). So
// duplicate faces, fans and fold-overs count as separate charts and their
// overlap is reported. Charts never span meshes (instances stay separate).
std::vector<int> uv1_charts(const Mesh& mesh, int first_chart, int& chart_count) {
    std::vector<glm::vec2> keys = mesh.uv1;
    for (glm::vec2& k : keys)  // NaN would break the ordering used to weld
        if (!std::isfinite(k.x) || !std::isfinite(k.y)) k = glm::vec2(std::numeric_limits<float>::infinity());
    const auto neighbours = manifold_neighbours(mesh.indices, weld_ids(keys));
    const std::size_t triangles = mesh.triangle_count();
    std::vector<int> winding(triangles);
    for (std::size_t t = 0; t < triangles; ++t) winding[t] = uv_winding(mesh, t);

    DisjointSets sets(triangles);
    for (std::size_t t = 0; t < triangles; ++t)
        for (int nb : neighbours[t])
            if (nb != kNoNeighbour && winding[t] * winding[nb] >= 0)
                sets.join(static_cast<std::uint32_t>(t), static_cast<std::uint32_t>(nb));

    std::vector<int> chart(triangles, -1), id_of_root(triangles, -1);
    chart_count = 0;
    for (std::size_t t = 0; t < triangles; ++t) {
        int& id = id_of_root[sets.find(static_cast<std::uint32_t>(t))];
        if (id < 0) id = chart_count++;
        chart[t] = first_chart + id;
    }
    return chart;
}

// sqrt(uv1 area in texels / world area): the density of an existing layout.
double average_density(const Scene& scene, int resolution) {
    double uv_area = 0.0, world_area = 0.0;
    for (const Mesh& mesh : scene.meshes)
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
            const Tri2 tri = texel_triangle(mesh, t, resolution);
            uv_area += 0.5 * std::abs((tri[1].x - tri[0].x) * (tri[2].y - tri[0].y) -
                                      (tri[1].y - tri[0].y) * (tri[2].x - tri[0].x));
            const glm::dvec3 p0(mesh.positions[mesh.indices[3 * t]]), p1(mesh.positions[mesh.indices[3 * t + 1]]),
                p2(mesh.positions[mesh.indices[3 * t + 2]]);
            world_area += 0.5 * glm::length(glm::cross(p1 - p0, p2 - p0));
        }
    return world_area > 0.0 && std::isfinite(uv_area) ? std::sqrt(uv_area / world_area) : 0.0;
}

}  // namespace

AtlasStats atlas_scene(Scene& scene, const AtlasOptions& options) {
    const Clock::time_point start = Clock::now();
    validate_options(options);
    AtlasStats stats;
    if (options.keep_valid_uv1 && scene.has_lightmap_uv() && uv1_is_valid(scene, options.resolution)) {
        report(options, "measure", 0.0f);
        stats = measure_atlas(scene, options.resolution, options.padding);
        stats.generated = false;
        report(options, "measure", 1.0f);
    } else {
        stats = generate_atlas(scene, options);
    }
    stats.seconds = seconds_since(start);
    return stats;
}

AtlasStats measure_atlas(const Scene& scene, int resolution, int padding) {
    const Clock::time_point start = Clock::now();
    validate_layout_arguments(resolution, padding);
    std::vector<std::vector<int>> chart_of_triangle;
    int charts = 0;
    for (const Mesh& mesh : scene.meshes) {
        if (!has_usable_uv1(mesh))
            throw std::runtime_error("atlas: mesh '" + mesh.name + "' has no usable uv1 to measure");
        for (std::uint32_t i : mesh.indices)
            if (i >= mesh.positions.size())
                throw std::runtime_error("atlas: mesh '" + mesh.name + "' has an index past its vertex count");
        int count = 0;
        chart_of_triangle.push_back(uv1_charts(mesh, charts, count));
        charts += count;
    }
    AtlasStats stats = measure_layout(scene, chart_of_triangle, charts, resolution, padding);
    stats.texels_per_meter = average_density(scene, resolution);
    stats.generated = false;
    stats.seconds = seconds_since(start);
    return stats;
}

bool uv1_is_valid(const Scene& scene, int resolution) {
    if (resolution < 1 || resolution > kMaxResolution) return false;
    for (const Mesh& mesh : scene.meshes) {
        if (!has_usable_uv1(mesh)) return false;
        for (const glm::vec2& uv : mesh.uv1)
            if (!uv_in_unit_square(uv)) return false;
    }
    std::vector<std::uint8_t> covered(static_cast<std::size_t>(resolution) * resolution, 0);
    bool overlap = false;
    for (const Mesh& mesh : scene.meshes)
        for (std::size_t t = 0; t < mesh.triangle_count() && !overlap; ++t)
            for_each_covered_centre(texel_triangle(mesh, t, resolution), resolution, resolution, [&](int x, int y) {
                std::uint8_t& c = covered[static_cast<std::size_t>(y) * resolution + x];
                overlap |= c != 0;
                c = 1;
            });
    return !overlap;
}

}  // namespace lc
