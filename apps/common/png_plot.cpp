#include "apps/common/png_plot.h"

#include "engine/image_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#define STB_EASY_FONT_IMPLEMENTATION
#include <stb/stb_easy_font.h>

namespace lc {
namespace {

struct Rgb {
    std::uint8_t r, g, b;
};

Rgb parse_color(const std::string& hex) {
    unsigned v = 0x1f77b4;
    if (hex.size() == 7 && hex[0] == '#') std::sscanf(hex.c_str() + 1, "%x", &v);
    return {std::uint8_t(v >> 16), std::uint8_t(v >> 8), std::uint8_t(v)};
}

class Canvas {
public:
    Canvas(int w, int h) : img_{w, h, std::vector<std::uint8_t>(std::size_t(w) * h * 4, 255)} {}
    void pixel(int x, int y, Rgb c) {
        if (x < 0 || y < 0 || x >= img_.width || y >= img_.height) return;
        std::uint8_t* p = &img_.rgba[(std::size_t(y) * img_.width + x) * 4];
        p[0] = c.r;
        p[1] = c.g;
        p[2] = c.b;
        p[3] = 255;
    }
    void rect(int x0, int y0, int x1, int y1, Rgb c) {
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) pixel(x, y, c);
    }
    // A line `thick` pixels wide (square brush).
    void line(double x0, double y0, double x1, double y1, Rgb c, int thick = 2) {
        const int steps = int(std::max({std::abs(x1 - x0), std::abs(y1 - y0), 1.0}));
        for (int i = 0; i <= steps; ++i) {
            const double t = double(i) / steps;
            const int x = int(std::lround(x0 + (x1 - x0) * t)), y = int(std::lround(y0 + (y1 - y0) * t));
            rect(x - thick / 2, y - thick / 2, x - thick / 2 + thick, y - thick / 2 + thick, c);
        }
    }
    // Text at 2x the font's size; align: 0 left, 1 centre, 2 right of x.
    void text(double x, double y, const std::string& s, int align = 0, Rgb c = {0, 0, 0}) {
        static char buffer[99999];
        const int scale = 2;
        const double w = stb_easy_font_width(const_cast<char*>(s.c_str())) * scale;
        const double left = align == 0 ? x : align == 1 ? x - w / 2 : x - w;
        const int quads = stb_easy_font_print(0, 0, const_cast<char*>(s.c_str()), nullptr, buffer, sizeof(buffer));
        const float* v = reinterpret_cast<const float*>(buffer);
        for (int q = 0; q < quads; ++q) {
            const float* a = v + q * 16;   // four vertices of 4 floats (x, y, z, colour)
            const float* b = a + 8;
            rect(int(left + a[0] * scale), int(y + a[1] * scale), int(left + b[0] * scale), int(y + b[1] * scale), c);
        }
    }
    const ByteImage& image() const { return img_; }

private:
    ByteImage img_;
};

std::string number(double v) {
    char s[32];
    if (v != 0.0 && (std::abs(v) >= 1e5 || std::abs(v) < 1e-2)) std::snprintf(s, sizeof s, "%.2g", v);
    else std::snprintf(s, sizeof s, "%.3g", v);
    return s;
}

}  // namespace

void write_line_plot_png(const LinePlot& plot, const std::filesystem::path& path, int width, int height) {
    const double W = width, H = height, left = 80, right = 20, top = 56, bottom = 50;
    double x0 = 1e300, x1 = -1e300, y0 = plot.log_y ? 1e300 : 0.0, y1 = -1e300;
    for (const Series& s : plot.series)
        for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
            if (plot.log_y && !(s.y[i] > 0.0)) continue;
            x0 = std::min(x0, s.x[i]);
            x1 = std::max(x1, s.x[i]);
            y0 = std::min(y0, s.y[i]);
            y1 = std::max(y1, s.y[i]);
        }
    if (!(x1 > x0)) { x0 = (x0 < 1e300 ? x0 : 0.0) - 1; x1 = x0 + 2; }
    if (!(y1 > y0)) y1 = (y0 < 1e300 ? y0 : 0.0) + 1;
    if (!(y0 < 1e300)) y0 = plot.log_y ? 0.1 : 0.0;
    if (plot.log_y) y0 *= 0.8;   // a series at the minimum stays off the axis
    auto ty = [&](double y) { return plot.log_y ? std::log10(std::max(y, y0)) : y; };
    const double ly0 = ty(y0), ly1 = ty(y1);
    auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * (W - left - right); };
    auto py = [&](double y) { return H - bottom - (ty(y) - ly0) / (ly1 - ly0) * (H - top - bottom); };
    Canvas c(width, height);
    const Rgb grid{221, 221, 221}, black{0, 0, 0};
    for (int i = 0; i <= 5; ++i) {
        const double yl = ly0 + (ly1 - ly0) * i / 5.0;
        const double yv = plot.log_y ? std::pow(10.0, yl) : yl;
        c.line(left, py(yv), W - right, py(yv), grid, 1);
        c.text(left - 6, py(yv) - 6, number(yv), 2);
        const double xv = x0 + (x1 - x0) * i / 5.0;
        c.text(px(xv), H - bottom + 8, number(xv), 1);
    }
    c.line(left, H - bottom, W - right, H - bottom, black, 1);
    c.line(left, top, left, H - bottom, black, 1);
    c.text(W / 2, 6, plot.title, 1);
    c.text(W / 2, H - 22, plot.x_label, 1);
    c.text(8, 30, plot.y_label, 0);
    double legend_y = top + 6;
    for (const Series& s : plot.series) {
        const Rgb col = parse_color(s.color);
        for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
            if (plot.log_y && !(s.y[i] > 0.0)) continue;
            if (s.points || i == 0) c.rect(int(px(s.x[i])) - 2, int(py(s.y[i])) - 2, int(px(s.x[i])) + 3, int(py(s.y[i])) + 3, col);
            if (!s.points && i > 0 && !(plot.log_y && !(s.y[i - 1] > 0.0))) c.line(px(s.x[i - 1]), py(s.y[i - 1]), px(s.x[i]), py(s.y[i]), col);
        }
        c.rect(int(W - right - 220), int(legend_y + 4), int(W - right - 200), int(legend_y + 8), col);
        c.text(W - right - 194, legend_y, s.name);
        legend_y += 20;
    }
    write_png(path, c.image());
}

}  // namespace lc
