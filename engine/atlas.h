// Lightmap atlas: gives every triangle of the scene its own region of one
// [0,1]^2 atlas in Mesh::uv1 (glTF TEXCOORD_1).
//
// Staged like xatlas: build_charts() groups connected, nearly coplanar
// triangles; pack_charts() scales all charts by one texel density (texels per
// metre, the same across the scene) and packs them with padding. atlas_scene()
// runs both, or keeps the scene's own uv1 when it is already valid.
#pragma once

#include "engine/scene.h"

#include <functional>
#include <string>

namespace lc {

struct AtlasOptions {
    int resolution = 1024;          // atlas size in texels (square)
    int padding = 2;                // free texels between charts (>= 2 for bilinear)
    float max_chart_angle_deg = 40.0f;  // a triangle joins a chart when its normal is
                                        // within this angle of the chart's normal
    float max_chart_extent = 0.25f; // longest chart side, as a fraction of the atlas
    bool keep_valid_uv1 = true;     // use the scene's uv1 when inside [0,1] and overlap-free
    // Called with (stage, fraction done in [0,1]) during long work; may be empty.
    std::function<void(const std::string&, float)> progress;
};

// Measured on the final atlas by conservative rasterization of every triangle
// (a triangle covers each texel its area touches).
struct AtlasStats {
    int resolution = 0;
    int charts = 0;
    std::size_t triangles = 0;          // triangles in the atlas
    double utilization = 0.0;           // covered texels / resolution^2
    std::size_t overlapping_texels = 0; // texels covered by two or more charts
    int min_padding_texels = 0;         // smallest free gap between two charts
                                        // (capped at 2 * padding + 1 when none is closer)
    double texels_per_meter = 0.0;      // texel density used for every chart
    bool generated = true;              // false when the scene's own uv1 was kept
    double seconds = 0.0;               // wall time of atlas_scene()
};

// Assigns Mesh::uv1 for every mesh. Throws std::runtime_error when the atlas
// cannot be built (e.g. resolution too small for the chart count and padding).
AtlasStats atlas_scene(Scene& scene, const AtlasOptions& options);

// Measures an existing uv1 layout (every mesh must have uv1). Charts are the
// groups of triangles connected through shared uv1 edges.
AtlasStats measure_atlas(const Scene& scene, int resolution, int padding);

// True when every mesh has uv1 inside [0,1]^2 and no texel centre is covered by
// two triangles at this resolution.
bool uv1_is_valid(const Scene& scene, int resolution);

}  // namespace lc
