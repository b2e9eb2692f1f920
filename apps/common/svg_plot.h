// Minimal SVG charts for benchmark reports: line plots with a legend, and
// horizontal share bars. No dependencies; the output opens in any browser.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace lc {

// Text escaped for SVG/XML content.
std::string svg_escape(const std::string& s);

struct Series {
    std::string name;
    std::vector<double> x, y;
    std::string color = "#1f77b4";
    bool points = false;   // dots instead of a line
};

struct LinePlot {
    std::string title, x_label, y_label;
    std::vector<Series> series;
    bool log_y = false;
};

void write_line_plot(const LinePlot& plot, const std::filesystem::path& path);

struct Share {
    std::string name;
    double value = 0.0;
};

// One horizontal bar per group, split into the shares (each group sums to 100 %).
struct ShareBars {
    std::string title;
    std::vector<std::string> groups;
    std::vector<std::vector<Share>> shares;   // per group
};

void write_share_bars(const ShareBars& bars, const std::filesystem::path& path);

}  // namespace lc
