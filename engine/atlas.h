// Lightmap atlas: gives every triangle of the scene its own region of one
// [0,1]^2 atlas in Mesh::uv1 (glTF TEXCOORD_1).
//
// Staged like xatlas (engine/atlas_charts, engine/atlas_pack, engine/atlas_raster):
//  1. charts: per mesh (never across meshes), triangles joined through
//     manifold, consistently oriented edges of position-welded vertices grow
//     breadth first while normals stay within max_chart_angle_deg of the seed's
//     and of the chart's normal and the chart stays within max_chart_extent;
//     charts under 8 texels (at the estimated density) then merge into a
//     neighbour while all normals stay within 85 degrees, since at that size
//     padding costs more than surface. Each chart is projected to its plane
//     and turned to its minimum-area rectangle; one that flips a triangle or
//     overlaps itself is split. Degenerate triangles get charts of their own.
//  2. pack: one texel density (texels per metre) for every chart, the largest
//     at which all fit; charts are placed bottom-left by their texel
//     footprint, in quarter turns, each kept `padding` texels from the others
//     (bounding rectangles beyond 2048 texels).
//  3. uv1 is written; vertices on chart seams are duplicated (positions,
//     normals, uv0 follow), triangle order and count stay.
// atlas_scene() runs these, or keeps the scene's own uv1 when it is valid.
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
                                    // (at the estimated density); <= 0: no limit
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
// cannot be built (e.g. resolution too small for the chart count and padding),
// for resolution outside [8, 8192], negative padding, or a malformed mesh.
// Deterministic: the same scene and options give bit-identical uv1.
AtlasStats atlas_scene(Scene& scene, const AtlasOptions& options);

// Measures an existing uv1 layout (every mesh must have uv1; throws
// std::runtime_error otherwise). Charts are the groups of triangles of one mesh
// connected through shared uv1 edges: an edge whose two uv1 endpoint values
// are equal, used once in each direction and by no other triangle, between two
// triangles of the same uv1 winding; so duplicate faces and fold-overs show
// as separate charts and their overlap is counted. texels_per_meter is then
// sqrt(uv1 area in texels / world area).
AtlasStats measure_atlas(const Scene& scene, int resolution, int padding);

// True when every mesh has uv1 inside [0,1]^2 and no texel centre is covered by
// two triangles at this resolution.
bool uv1_is_valid(const Scene& scene, int resolution);

}  // namespace lc
