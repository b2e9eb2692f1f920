#include "apps/common/experiments.h"
#include "apps/common/svg_plot.h"

#include "apps/common/cli_args.h"
#include "engine/log.h"
#include "gi/reference_tracer.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <stdexcept>

namespace lc {

std::vector<std::string> comma_items(const std::string& value) {
    std::vector<std::string> out;
    std::istringstream in(value);
    for (std::string item; std::getline(in, item, ',');)
        if (!item.empty()) out.push_back(item);
    return out;
}

std::vector<int> parse_int_list(const std::string& flag, const std::string& value, int min, int max) {
    std::vector<int> out;
    for (const std::string& item : comma_items(value)) out.push_back(parse_int(flag, item, min, max));
    if (out.empty()) throw UsageError(flag + " " + value + ": expected a comma-separated list of integers");
    return out;
}

std::vector<float> parse_float_list(const std::string& flag, const std::string& value, float min, float max) {
    std::vector<float> out;
    for (const std::string& item : comma_items(value)) {
        const float f = parse_float(flag, item);
        if (!(f >= min && f <= max)) throw UsageError(cat(flag, " ", item, ": each value must be between ", min, " and ", max));
        out.push_back(f);
    }
    if (out.empty()) throw UsageError(flag + " " + value + ": expected a comma-separated list of numbers");
    return out;
}

double ssim_of_luminance(const std::vector<double>& a, const std::vector<double>& b, int width, int height) {
    double range = 0.0;
    for (double v : b) range = std::max(range, v);
    if (range <= 0.0) range = 1.0;
    const double c1 = (0.01 * range) * (0.01 * range), c2 = (0.03 * range) * (0.03 * range);
    double sum = 0.0;
    int windows = 0;
    for (int y0 = 0; y0 + 8 <= height; y0 += 4)
        for (int x0 = 0; x0 + 8 <= width; x0 += 4) {
            double ma = 0, mb = 0;
            for (int y = y0; y < y0 + 8; ++y)
                for (int x = x0; x < x0 + 8; ++x) {
                    ma += a[y * width + x];
                    mb += b[y * width + x];
                }
            ma /= 64.0;
            mb /= 64.0;
            double va = 0, vb = 0, cov = 0;
            for (int y = y0; y < y0 + 8; ++y)
                for (int x = x0; x < x0 + 8; ++x) {
                    const double da = a[y * width + x] - ma, db = b[y * width + x] - mb;
                    va += da * da;
                    vb += db * db;
                    cov += da * db;
                }
            va /= 63.0;
            vb /= 63.0;
            cov /= 63.0;
            sum += ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
            ++windows;
        }
    return windows ? sum / windows : 1.0;
}

namespace {
// Rec. 709 luminance of each RGBA pixel, times `scale`; non-finite values count as 0.
template <class Image>
std::vector<double> luminance_plane(const Image& img, double scale) {
    std::vector<double> y(static_cast<std::size_t>(img.width) * img.height);
    for (std::size_t i = 0; i < y.size(); ++i) {
        const double v = 0.2126 * img.rgba[i * 4] + 0.7152 * img.rgba[i * 4 + 1] + 0.0722 * img.rgba[i * 4 + 2];
        y[i] = std::isfinite(v) ? v * scale : 0.0;
    }
    return y;
}

template <class Image>
double ssim_of_images(const Image& test, const Image& reference, double scale) {
    if (test.width != reference.width || test.height != reference.height)
        throw std::invalid_argument("ssim_luminance: images differ in size");
    return ssim_of_luminance(luminance_plane(test, scale), luminance_plane(reference, scale), test.width, test.height);
}
}  // namespace

double ssim_luminance(const FloatImage& test, const FloatImage& reference) { return ssim_of_images(test, reference, 1.0); }

double ssim_luminance(const ByteImage& test, const ByteImage& reference) {
    return ssim_of_images(test, reference, 1.0 / 255.0);
}

std::vector<ExperimentView> experiment_views(const Scene& scene, const Camera& first, int count, float aspect) {
    std::vector<ExperimentView> views;
    const InsideTest solid(scene);
    views.push_back({first.name.empty() ? "camera" : "camera '" + first.name + "'",
                     pose_looking_at(0.0, first.position, first.position + first.forward, first.yfov, aspect)});
    const Bounds b = scene.bounds();
    const glm::vec3 c = b.center(), ext = b.max - b.min;
    const float r = 0.5f * std::max({ext.x, ext.z, 1e-6f});
    for (int k = 1; k < count; ++k) {
        const float az = 6.2831853f * (k - 1) / std::max(count - 1, 1) + 0.3f;
        const glm::vec3 dir(std::cos(az), 0.0f, std::sin(az));
        const float h = (k % 2 ? -0.15f : 0.1f) * ext.y;
        glm::vec3 eye = c - dir * (0.3f * r) + glm::vec3(0.0f, h, 0.0f);
        const glm::vec3 target = c + dir * r + glm::vec3(0.0f, h - 0.2f * ext.y, 0.0f);
        // An eye inside geometry (builtin:cornell's tall block) sees only the
        // inside of a solid: step it forward along the view until it is out,
        // so it looks away from the solid's face. (Stepped back, it came out
        // behind the face with the face filling the frame from a few cm.)
        // Only if the solid goes on ahead does it step back instead.
        const glm::vec3 start = eye;
        for (int step = 0; step < 20 && solid.inside(eye); ++step) eye += dir * (0.05f * r);
        if (solid.inside(eye)) eye = start;
        for (int step = 0; step < 20 && solid.inside(eye); ++step) eye -= dir * (0.05f * r);
        std::ostringstream name;
        name << "azimuth " << std::lround(glm::degrees(az)) << " deg, height " << std::setprecision(3)
             << (eye.y - b.min.y) / std::max(ext.y, 1e-6f) << " of the bounds";
        views.push_back({name.str(), pose_looking_at(0.0, eye, target, glm::radians(60.0f), aspect)});
    }
    return views;
}

FloatImage renderable_reference(const FloatImage& reference, int steps) {
    FloatImage img = reference;
    const int w = img.width, h = img.height;
    std::vector<std::uint8_t> valid(static_cast<std::size_t>(w) * h);
    for (std::size_t i = 0; i < valid.size(); ++i) valid[i] = img.rgba[i * 4 + 3] >= 0.0f;
    for (int s = 0; s < steps; ++s) {
        std::vector<std::uint8_t> next = valid;
        FloatImage out = img;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                if (valid[y * w + x]) continue;
                float sum[3] = {0, 0, 0};
                int n = 0;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int xx = x + dx, yy = y + dy;
                        if ((dx || dy) && xx >= 0 && yy >= 0 && xx < w && yy < h && valid[yy * w + xx]) {
                            for (int c = 0; c < 3; ++c) sum[c] += img.at(xx, yy)[c];
                            ++n;
                        }
                    }
                if (n) {
                    for (int c = 0; c < 3; ++c) out.at(x, y)[c] = sum[c] / n;
                    next[y * w + x] = 1;
                }
            }
        img = std::move(out);
        valid = std::move(next);
    }
    for (std::size_t i = 0; i < valid.size(); ++i) {
        if (!valid[i])
            for (int c = 0; c < 3; ++c) img.rgba[i * 4 + c] = 0.0f;
        img.rgba[i * 4 + 3] = 0.0f;
    }
    return img;
}

FloatImage without_specular(const FloatImage& lightmap) {
    FloatImage img = lightmap;
    for (std::size_t i = 3; i < img.rgba.size(); i += 4) img.rgba[i] = 0.0f;
    return img;
}

FloatImage side_by_side(const std::vector<FloatImage>& images, int gap) {
    FloatImage out;
    for (const FloatImage& i : images) {
        out.width += i.width;
        out.height = std::max(out.height, i.height);
    }
    out.width += gap * (static_cast<int>(images.size()) - 1);
    out.rgba.assign(static_cast<std::size_t>(out.width) * out.height * 4, 0.0f);
    for (std::size_t i = 3; i < out.rgba.size(); i += 4) out.rgba[i] = 1.0f;
    int x0 = 0;
    for (const FloatImage& img : images) {
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < img.width; ++x) std::copy_n(img.at(x, y), 4, out.at(x0 + x, y));
        x0 += img.width + gap;
    }
    return out;
}

FloatImage abs_difference(const FloatImage& a, const FloatImage& b, float scale) {
    FloatImage d = a;
    for (std::size_t i = 0; i < d.rgba.size(); ++i)
        d.rgba[i] = (i % 4 == 3) ? 1.0f : scale * std::abs(a.rgba[i] - b.rgba[i]);
    return d;
}

std::vector<std::size_t> pareto_front(const std::vector<double>& x, const std::vector<double>& y) {
    std::vector<std::size_t> order(x.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b] || (x[a] == x[b] && y[a] < y[b]); });
    std::vector<std::size_t> front;
    double best = 1e300;
    for (std::size_t i : order)
        if (std::isfinite(x[i]) && std::isfinite(y[i]) && y[i] < best) {
            front.push_back(i);
            best = y[i];
        }
    return front;
}

namespace {

const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"};

std::string escape(const std::string& s) { return svg_escape(s); }

std::string marker(int shape, double x, double y, const char* color) {
    std::ostringstream o;
    const double s = 5;
    switch (shape % 5) {
    case 0: o << "<circle cx='" << x << "' cy='" << y << "' r='" << s << "' fill='" << color << "'/>"; break;
    case 1: o << "<rect x='" << x - s << "' y='" << y - s << "' width='" << 2 * s << "' height='" << 2 * s << "' fill='" << color << "'/>"; break;
    case 2: o << "<polygon points='" << x << "," << y - s * 1.2 << " " << x - s * 1.1 << "," << y + s << " " << x + s * 1.1 << "," << y + s << "' fill='" << color << "'/>"; break;
    case 3: o << "<polygon points='" << x << "," << y - s * 1.3 << " " << x + s * 1.3 << "," << y << " " << x << "," << y + s * 1.3 << " " << x - s * 1.3 << "," << y << "' fill='" << color << "'/>"; break;
    default: o << "<path d='M" << x - s << "," << y - s << " L" << x + s << "," << y + s << " M" << x - s << "," << y + s << " L" << x + s << "," << y - s << "' stroke='" << color << "' stroke-width='2.5'/>"; break;
    }
    return o.str();
}

std::string num(double v) {
    std::ostringstream s;
    s << std::setprecision(3) << v;
    return s.str();
}

}  // namespace

void write_scatter_plot(const ScatterPlot& plot, const std::filesystem::path& path) {
    const double W = 860, H = 480, left = 75, right = 190, top = 40, bottom = 55;
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    auto tx = [&](double x) { return plot.log_x ? std::log10(std::max(x, 1e-9)) : x; };
    for (const ScatterPoint& p : plot.points) {
        if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
        x0 = std::min(x0, tx(p.x));
        x1 = std::max(x1, tx(p.x));
        y0 = std::min(y0, p.y);
        y1 = std::max(y1, p.y);
    }
    if (!(x1 > x0)) { x0 -= 0.5; x1 += 0.5; }
    if (!(y1 > y0)) { y0 -= 0.5; y1 += 0.5; }
    const double padx = 0.05 * (x1 - x0), pady = 0.08 * (y1 - y0);
    x0 -= padx; x1 += padx; y0 -= pady; y1 += pady;
    auto px = [&](double x) { return left + (tx(x) - x0) / (x1 - x0) * (W - left - right); };
    auto py = [&](double y) { return H - bottom - (y - y0) / (y1 - y0) * (H - top - bottom); };
    std::ostringstream o;
    o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H
      << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n";
    o << "<text x='" << (W - right + left) / 2 << "' y='22' text-anchor='middle' font-size='15'>" << escape(plot.title) << "</text>\n";
    o << "<line x1='" << left << "' y1='" << H - bottom << "' x2='" << W - right << "' y2='" << H - bottom << "' stroke='black'/>\n";
    o << "<line x1='" << left << "' y1='" << top << "' x2='" << left << "' y2='" << H - bottom << "' stroke='black'/>\n";
    // x ticks: powers of ten and 2x, 5x on a log axis.
    if (plot.log_x) {
        for (int e = static_cast<int>(std::floor(x0)); e <= static_cast<int>(std::ceil(x1)); ++e)
            for (double m : {1.0, 2.0, 5.0}) {
                const double v = m * std::pow(10.0, e);
                if (std::log10(v) < x0 || std::log10(v) > x1) continue;
                o << "<line x1='" << px(v) << "' y1='" << top << "' x2='" << px(v) << "' y2='" << H - bottom << "' stroke='#eee'/>";
                o << "<text x='" << px(v) << "' y='" << H - bottom + 16 << "' text-anchor='middle'>" << num(v) << "</text>\n";
            }
    } else {
        for (int i = 0; i <= 5; ++i) {
            const double v = x0 + (x1 - x0) * i / 5.0;
            o << "<text x='" << px(v) << "' y='" << H - bottom + 16 << "' text-anchor='middle'>" << num(v) << "</text>\n";
        }
    }
    for (int i = 0; i <= 5; ++i) {
        const double v = y0 + (y1 - y0) * i / 5.0;
        o << "<line x1='" << left << "' y1='" << py(v) << "' x2='" << W - right << "' y2='" << py(v) << "' stroke='#ddd'/>";
        o << "<text x='" << left - 6 << "' y='" << py(v) + 4 << "' text-anchor='end'>" << num(v) << "</text>\n";
    }
    o << "<text x='" << (W - right + left) / 2 << "' y='" << H - 14 << "' text-anchor='middle'>" << escape(plot.x_label) << "</text>\n";
    o << "<text transform='translate(18," << (H - bottom + top) / 2 << ") rotate(-90)' text-anchor='middle'>"
      << escape(plot.y_label) << "</text>\n";
    // Pareto front.
    if (!plot.front.empty()) {
        o << "<polyline fill='none' stroke='#444' stroke-width='1.5' stroke-dasharray='5,3' points='";
        for (std::size_t i : plot.front) o << px(plot.points[i].x) << "," << py(plot.points[i].y) << " ";
        o << "'/>\n";
    }
    std::map<std::string, int> groups;
    for (const ScatterPoint& p : plot.points)
        if (!groups.count(p.group)) groups.emplace(p.group, static_cast<int>(groups.size()));
    for (const ScatterPoint& p : plot.points) {
        if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
        const int g = groups[p.group];
        const double x = px(p.x), y = py(p.y);
        if (p.highlight) o << "<circle cx='" << x << "' cy='" << y << "' r='10' fill='none' stroke='black' stroke-width='1.5'/>";
        o << marker(g, x, y, kColors[g % 8]);
        o << "<text x='" << x + 8 << "' y='" << y - 6 << "' font-size='10' fill='#333'>" << escape(p.label) << "</text>\n";
    }
    // Legend.
    double ly = top + 10;
    for (const auto& [name, g] : groups) {
        o << marker(g, W - right + 20, ly - 4, kColors[g % 8]);
        o << "<text x='" << W - right + 32 << "' y='" << ly << "'>" << escape(name) << "</text>\n";
        ly += 20;
    }
    o << "<circle cx='" << W - right + 20 << "' cy='" << ly - 4 << "' r='8' fill='none' stroke='black' stroke-width='1.5'/>";
    o << "<text x='" << W - right + 32 << "' y='" << ly << "'>default settings</text>\n";
    ly += 20;
    o << "<line x1='" << W - right + 10 << "' y1='" << ly - 4 << "' x2='" << W - right + 28 << "' y2='" << ly - 4
      << "' stroke='#444' stroke-width='1.5' stroke-dasharray='5,3'/>";
    o << "<text x='" << W - right + 32 << "' y='" << ly << "'>Pareto front</text>\n";
    o << "</svg>\n";
    std::ofstream out(path);
    out << o.str();
    if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

std::string shell_quote(const std::string& arg) {
    std::string out = "'";
    for (char c : arg) {
        if (c == '\'') out += "'\\''";
        else out += c;
    }
    return out + "'";
}

}  // namespace lc
