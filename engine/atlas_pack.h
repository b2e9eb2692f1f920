// Packing for the lightmap atlas: one texel density for every chart, the
// largest at which all charts fit the atlas with padding.
//
// Two packers share one contract (footprints of different charts at least
// `padding` free texels apart, every core inside the atlas):
//  - the footprint packer places each chart's texel mask (its conservative
//    footprint) bottom-left against the masks already placed, grown by the
//    padding, in four quarter turns, so charts nest into each other's empty
//    corners and holes (arches, triangles);
//  - the skyline packer places bounding rectangles grown by the padding; it
//    needs no masks and serves atlases too large for the footprint packer.
#pragma once

#include <glm/glm.hpp>

#include <cstdint>
#include <functional>
#include <vector>

namespace lc::atlas_detail {

// Where one chart's core (the texels its footprint may touch) lies in the atlas.
struct Placement {
    int x = 0, y = 0;            // atlas texel of the turned core's lower-left corner
    int core_w = 0, core_h = 0;  // core size in the chart's own axes (before turning)
    int turns = 0;               // quarter turns counter-clockwise, 0..3
};

// The atlas texel of chart-core texel (i, j) once placed; the same mapping, on
// continuous coordinates, places the chart's uv1.
glm::ivec2 placed_texel(const Placement& place, int i, int j);
glm::dvec2 placed_point(const Placement& place, const glm::dvec2& core_point);

struct PackedAtlas {
    double texels_per_meter = 0.0;
    std::vector<Placement> placements;  // one per chart, in input order
};

// Core texels for a chart side of `metres` at `density`: at least one, and
// enough that the chart sits centred with a small margin from the core edge,
// so its conservative footprint never reaches past the core.
int core_texels(double metres, double density);

// Fills cells (core_w * core_h, row-major from the core's lower-left) with 1
// where chart `chart` at `density` has its conservative footprint.
using FootprintFn = std::function<void(std::size_t chart, double density, int core_w, int core_h,
                                       std::vector<std::uint8_t>& cells)>;

// The footprint packer's search grows about with the atlas area squared; at
// 2048 real scenes take 10-20 s, at 4096 one to two minutes, so larger
// atlases use the skyline packer (seconds, but about a quarter less texel
// density).
constexpr int kMaxFootprintPackerResolution = 2048;

// Packs charts of the given sizes (metres) at one density into a
// resolution^2 atlas. With a footprint function (and a resolution the
// footprint packer supports) charts pack by footprint, otherwise by bounding
// rectangle. Returns false when they do not fit.
bool pack_at_density(const std::vector<glm::dvec2>& sizes, const FootprintFn& footprint, double density,
                     int resolution, int padding, std::vector<Placement>& placements);

// Largest density (to 0.25 %) at which every chart fits, searched from a
// guess from the charts' area; or start_density itself when that is given
// (> 0) and fits (a repack after splitting a few charts). Throws std::runtime_error
// when they do not fit even at one core texel per chart. progress (may be
// empty) gets the fraction of the search done.
PackedAtlas pack_charts(const std::vector<glm::dvec2>& sizes, const FootprintFn& footprint, int resolution,
                        int padding, const std::function<void(float)>& progress, double start_density = 0.0);

}  // namespace lc::atlas_detail
