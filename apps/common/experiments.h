// Helpers for the experiment benchmarks (bench sweep, bench views, bench
// all): list flags, SSIM, deterministic views, reference lightmaps made fit
// for rendering, the Pareto front and its scatter plot.
#pragma once

#include "engine/camera.h"
#include "engine/image_io.h"
#include "engine/scene.h"
#include "gi/dead_reckoning.h"

#include <filesystem>
#include <string>
#include <vector>

namespace lc {

// The non-empty items of "a,b,,c": every list flag's split.
std::vector<std::string> comma_items(const std::string& value);
// "64,128,256" -> {64, 128, 256}; throws UsageError naming the flag.
std::vector<int> parse_int_list(const std::string& flag, const std::string& value, int min, int max);
// "0.75,1" -> {0.75, 1}, each in [min, max]; throws UsageError naming the flag.
std::vector<float> parse_float_list(const std::string& flag, const std::string& value, float min, float max);

// Mean SSIM (Wang et al. 2004) of the luminance of two linear images of the
// same size: 8x8 windows, stride 4, dynamic range from `reference` (the same
// metric as tests/image_compare.h).
double ssim_luminance(const FloatImage& test, const FloatImage& reference);
// The same on two 8-bit display pictures (sRGB codes, alpha ignored): what a
// viewer sees, e.g. a decoded video frame against the unencoded one.
double ssim_luminance(const ByteImage& test, const ByteImage& reference);
// The same on luminance planes (row-major, width x height; range from `b`).
double ssim_of_luminance(const std::vector<double>& a, const std::vector<double>& b, int width, int height);

// The experiment views: view 0 is `first` (the scene's camera or --look-at);
// the others look out from near the bounds' centre at evenly spaced azimuths,
// alternating a little below and above the centre, tilted slightly down.
struct ExperimentView {
    std::string name;
    CameraPose pose;
};
std::vector<ExperimentView> experiment_views(const Scene& scene, const Camera& first, int count, float aspect);

// A reference lightmap (A = -1 where it has no value) made renderable like a
// VCT lightmap: `steps` rounds of 8-neighbour dilation into the texels
// without a value, then A = 0 (no specular term).
FloatImage renderable_reference(const FloatImage& reference, int steps = 4);
// A copy with A = 0, so a render shows the diffuse indirect light only.
FloatImage without_specular(const FloatImage& lightmap);

// Images side by side (same height), with `gap` black columns between them.
FloatImage side_by_side(const std::vector<FloatImage>& images, int gap = 4);
// |a - b| per channel, times `scale`.
FloatImage abs_difference(const FloatImage& a, const FloatImage& b, float scale = 1.0f);

// Indices of the points no other point beats in both (smaller is better),
// sorted by x.
std::vector<std::size_t> pareto_front(const std::vector<double>& x, const std::vector<double>& y);

// Error against time: one marker shape and colour per group, the Pareto front
// as a line, the default point ringed; x on a log axis.
struct ScatterPoint {
    std::string group, label;
    double x = 0.0, y = 0.0;
    bool highlight = false;
};
struct ScatterPlot {
    std::string title, x_label, y_label;
    std::vector<ScatterPoint> points;
    std::vector<std::size_t> front;   // indices into points
    bool log_x = true;
};
void write_scatter_plot(const ScatterPlot& plot, const std::filesystem::path& path);

// Quotes a command-line argument for /bin/sh.
std::string shell_quote(const std::string& arg);

}  // namespace lc
