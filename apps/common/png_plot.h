// The line plots of svg_plot.h as PNG images too (for viewers without SVG):
// rasterized here, text in stb_easy_font's built-in bitmap font.
#pragma once

#include "apps/common/svg_plot.h"

#include <filesystem>

namespace lc {

void write_line_plot_png(const LinePlot& plot, const std::filesystem::path& path, int width = 800, int height = 420);

}  // namespace lc
