// Error of a lightmap against a reference (gi/reference_tracer), for the
// speed-against-error benchmarks. Compares the diffuse part only: the
// luminance of RGB (indirect irradiance / pi), over the texels of a mask.
#pragma once

#include "engine/image_io.h"

#include <cstdint>
#include <vector>

namespace lc {

struct LightmapErrorOptions {
    // Relative errors divide by max(reference luminance, floor), with
    // floor = floor_fraction * mean reference luminance over the mask, so
    // texels in near darkness do not dominate. If the reference is zero on the
    // whole mask, mean_relative is 0 for a zero test image and Inf otherwise.
    double floor_fraction = 0.01;
};

struct LightmapError {
    std::size_t compared = 0;        // masked texels where both values are finite
    std::size_t non_finite = 0;      // masked texels skipped: a NaN/Inf in either image
    double rmse = 0.0;               // sqrt(mean (Y_test - Y_ref)^2)
    double mean_relative = 0.0;      // mean |Y_test - Y_ref| / max(Y_ref, floor)
    double max_abs = 0.0;            // max |Y_test - Y_ref|
    double bias = 0.0;               // mean (Y_test - Y_ref)
    double mean_reference = 0.0;     // mean Y_ref
    double mean_test = 0.0;          // mean Y_test
    double relative_rmse = 0.0;      // rmse / mean_reference (0 when that is 0)
    double floor = 0.0;              // the floor used
};

// Luminance weights of shaders/gi/cone_trace.glsl (Rec. 709).
double lightmap_luminance(const float* rgba);

// `test` and `reference` must have the same size and `mask` one byte per
// texel (non-zero = compare); throws std::invalid_argument naming what
// differs otherwise.
LightmapError lightmap_error(const FloatImage& test, const FloatImage& reference, const std::vector<std::uint8_t>& mask,
                             const LightmapErrorOptions& options = {});

}  // namespace lc
