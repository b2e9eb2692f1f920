// Packing for the lightmap atlas: one texel density for every chart, the
// largest at which all charts fit the atlas with padding (skyline packer).
#pragma once

#include <glm/glm.hpp>

#include <functional>
#include <vector>

namespace lc::atlas_detail {

// Where one chart's core (the texels its footprint may touch) lies in the atlas.
struct Placement {
    int x = 0, y = 0;            // atlas texel of the core's lower-left corner
    int core_w = 0, core_h = 0;  // core size in the chart's own axes (before rotation)
    bool rotated = false;        // chart u axis runs along atlas y
};

struct PackedAtlas {
    double texels_per_meter = 0.0;
    std::vector<Placement> placements;  // one per chart, in input order
};

// Core texels for a chart side of `metres` at `density`: at least one, and
// enough that the chart sits centred with a small margin from the core edge,
// so its conservative footprint never reaches past the core.
int core_texels(double metres, double density);

// Packs charts of the given sizes (metres) at one density into a
// resolution^2 atlas; each takes its core plus `padding` texels. Returns false
// when they do not fit.
bool pack_at_density(const std::vector<glm::dvec2>& sizes, double density, int resolution, int padding,
                     std::vector<Placement>& placements);

// Largest density (bisection) at which every chart fits. Throws
// std::runtime_error when they do not fit even at one core texel per chart.
// progress (may be empty) gets the fraction of the search done.
PackedAtlas pack_charts(const std::vector<glm::dvec2>& sizes, int resolution, int padding,
                        const std::function<void(float)>& progress);

}  // namespace lc::atlas_detail
