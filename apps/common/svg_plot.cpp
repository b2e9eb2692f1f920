#include "apps/common/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <stdexcept>

namespace lc {

std::string svg_escape(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '<') out += "&lt;";
        else if (c == '>') out += "&gt;";
        else if (c == '&') out += "&amp;";
        else out += c;
    }
    return out;
}

namespace {

const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
                          "#bcbd22", "#17becf", "#393b79", "#637939"};

std::string escape(const std::string& s) { return svg_escape(s); }

std::string number(double v) {
    std::ostringstream s;
    if (v != 0.0 && (std::abs(v) >= 1e5 || std::abs(v) < 1e-2)) s << std::setprecision(2) << std::scientific << v;
    else s << std::setprecision(3) << v;
    return s.str();
}

void save(const std::filesystem::path& path, const std::string& svg) {
    std::ofstream out(path);
    out << svg;
    if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

}  // namespace

void write_line_plot(const LinePlot& plot, const std::filesystem::path& path) {
    const double W = 800, H = 420, left = 70, right = 20, top = 40, bottom = 50;
    double x0 = 1e300, x1 = -1e300, y0 = plot.log_y ? 1e300 : 0.0, y1 = -1e300;
    for (const Series& s : plot.series)
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            x0 = std::min(x0, s.x[i]);
            x1 = std::max(x1, s.x[i]);
            const double y = s.y[i];
            if (plot.log_y && !(y > 0.0)) continue;
            y0 = std::min(y0, y);
            y1 = std::max(y1, y);
        }
    if (!(x1 > x0)) { x0 -= 1; x1 += 1; }
    if (!(y1 > y0)) { y1 = y0 + 1; }
    auto ty = [&](double y) { return plot.log_y ? std::log10(std::max(y, y0)) : y; };
    const double ly0 = ty(y0), ly1 = ty(y1);
    auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * (W - left - right); };
    auto py = [&](double y) { return H - bottom - (ty(y) - ly0) / (ly1 - ly0) * (H - top - bottom); };
    std::ostringstream o;
    o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H
      << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n";
    o << "<text x='" << W / 2 << "' y='22' text-anchor='middle' font-size='15'>" << escape(plot.title) << "</text>\n";
    o << "<line x1='" << left << "' y1='" << H - bottom << "' x2='" << W - right << "' y2='" << H - bottom << "' stroke='black'/>\n";
    o << "<line x1='" << left << "' y1='" << top << "' x2='" << left << "' y2='" << H - bottom << "' stroke='black'/>\n";
    for (int i = 0; i <= 5; ++i) {
        const double xv = x0 + (x1 - x0) * i / 5.0;
        o << "<text x='" << px(xv) << "' y='" << H - bottom + 16 << "' text-anchor='middle'>" << number(xv) << "</text>\n";
        const double yl = ly0 + (ly1 - ly0) * i / 5.0;
        const double yv = plot.log_y ? std::pow(10.0, yl) : yl;
        o << "<text x='" << left - 6 << "' y='" << py(yv) + 4 << "' text-anchor='end'>" << number(yv) << "</text>\n";
        o << "<line x1='" << left << "' y1='" << py(yv) << "' x2='" << W - right << "' y2='" << py(yv)
          << "' stroke='#ddd'/>\n";
    }
    o << "<text x='" << W / 2 << "' y='" << H - 12 << "' text-anchor='middle'>" << escape(plot.x_label) << "</text>\n";
    o << "<text transform='translate(16," << H / 2 << ") rotate(-90)' text-anchor='middle'>" << escape(plot.y_label)
      << "</text>\n";
    for (std::size_t k = 0; k < plot.series.size(); ++k) {
        const Series& s = plot.series[k];
        if (s.points) {
            for (std::size_t i = 0; i < s.x.size(); ++i)
                if (!plot.log_y || s.y[i] > 0.0)
                    o << "<circle cx='" << px(s.x[i]) << "' cy='" << py(s.y[i]) << "' r='3' fill='" << s.color << "'/>\n";
        } else {
            o << "<polyline fill='none' stroke='" << s.color << "' stroke-width='1.5' points='";
            for (std::size_t i = 0; i < s.x.size(); ++i)
                if (!plot.log_y || s.y[i] > 0.0) o << px(s.x[i]) << "," << py(s.y[i]) << " ";
            o << "'/>\n";
        }
        const double lx = left + 12, ly = top + 8 + 16 * k;
        o << "<rect x='" << lx << "' y='" << ly - 9 << "' width='14' height='10' fill='" << s.color << "'/>";
        o << "<text x='" << lx + 20 << "' y='" << ly << "'>" << escape(s.name) << "</text>\n";
    }
    o << "</svg>\n";
    save(path, o.str());
}

void write_share_bars(const ShareBars& bars, const std::filesystem::path& path) {
    const double W = 800, left = 170, right = 20, top = 40, bar = 28, gap = 18;
    std::map<std::string, std::string> colors;
    for (const auto& group : bars.shares)
        for (const Share& s : group)
            if (!colors.count(s.name)) colors[s.name] = kPalette[colors.size() % 12];
    const double H = top + bars.groups.size() * (bar + gap) + 30 + 18 * ((colors.size() + 3) / 4);
    std::ostringstream o;
    o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H
      << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n";
    o << "<text x='" << W / 2 << "' y='22' text-anchor='middle' font-size='15'>" << escape(bars.title) << "</text>\n";
    for (std::size_t g = 0; g < bars.groups.size(); ++g) {
        const double y = top + g * (bar + gap);
        o << "<text x='" << left - 8 << "' y='" << y + bar / 2 + 4 << "' text-anchor='end'>" << escape(bars.groups[g]) << "</text>\n";
        double total = 0.0;
        for (const Share& s : bars.shares[g]) total += s.value;
        double x = left;
        for (const Share& s : bars.shares[g]) {
            const double w = total > 0 ? s.value / total * (W - left - right) : 0.0;
            o << "<rect x='" << x << "' y='" << y << "' width='" << w << "' height='" << bar << "' fill='" << colors[s.name]
              << "'><title>" << escape(s.name) << " " << number(total > 0 ? 100.0 * s.value / total : 0.0) << " %</title></rect>\n";
            if (w > 40)
                o << "<text x='" << x + w / 2 << "' y='" << y + bar / 2 + 4 << "' text-anchor='middle' fill='white'>"
                  << number(100.0 * s.value / total) << "%</text>\n";
            x += w;
        }
    }
    std::size_t k = 0;
    for (const auto& [name, color] : colors) {
        const double lx = left + (k % 4) * 150, ly = top + bars.groups.size() * (bar + gap) + 12 + 18 * (k / 4);
        o << "<rect x='" << lx << "' y='" << ly - 9 << "' width='14' height='10' fill='" << color << "'/>";
        o << "<text x='" << lx + 20 << "' y='" << ly << "'>" << escape(name) << "</text>\n";
        ++k;
    }
    o << "</svg>\n";
    save(path, o.str());
}

}  // namespace lc
