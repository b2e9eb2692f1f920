#include "engine/atlas_pack.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace lc::atlas_detail {

namespace {

// Free margin (texels) a chart keeps from its core's edge, split between the
// two sides; larger than the footprint epsilon and the float rounding of uv1.
constexpr double kCoreMargin = 0.05;

// Bottom-left skyline packer: the top outline of everything placed, as
// segments sorted by x that together span the bin's width.
class Skyline {
public:
    Skyline(int width, int height) : width_(width), height_(height), segments_{{0, 0, width}} {}

    struct Spot {
        std::size_t segment = 0;
        int x = 0, y = 0;
    };

    // The spot with the lowest top edge for a w x h rectangle (leftmost among
    // equals), or false when it fits nowhere. `best_top` prunes: only spots
    // with a lower top are reported.
    bool find(int w, int h, Spot& spot, int& best_top) const {
        bool found = false;
        for (std::size_t i = 0; i < segments_.size(); ++i) {
            const int x = segments_[i].x;
            if (x + w > width_) break;
            int y = 0;
            bool fits = true;
            for (std::size_t j = i, left = static_cast<std::size_t>(w); left > 0; ++j) {
                y = std::max(y, segments_[j].y);
                if (y + h >= best_top || y + h > height_) {
                    fits = false;
                    break;
                }
                left -= std::min<std::size_t>(left, static_cast<std::size_t>(segments_[j].w));
            }
            if (!fits) continue;
            best_top = y + h;
            spot = {i, x, y};
            found = true;
        }
        return found;
    }

    void place(const Spot& spot, int w, int h) {
        const int right = spot.x + w;
        std::size_t i = spot.segment;
        segments_.insert(segments_.begin() + static_cast<std::ptrdiff_t>(i), Segment{spot.x, spot.y + h, w});
        // Trim the segments the new one now covers.
        std::size_t j = i + 1;
        while (j < segments_.size() && segments_[j].x < right) {
            const int covered = right - segments_[j].x;
            if (covered >= segments_[j].w) {
                segments_.erase(segments_.begin() + static_cast<std::ptrdiff_t>(j));
                continue;
            }
            segments_[j].x += covered;
            segments_[j].w -= covered;
            break;
        }
        merge_level_neighbours(i);
    }

private:
    struct Segment {
        int x, y, w;
    };

    void merge_level_neighbours(std::size_t i) {
        if (i + 1 < segments_.size() && segments_[i + 1].y == segments_[i].y) {
            segments_[i].w += segments_[i + 1].w;
            segments_.erase(segments_.begin() + static_cast<std::ptrdiff_t>(i + 1));
        }
        if (i > 0 && segments_[i - 1].y == segments_[i].y) {
            segments_[i - 1].w += segments_[i].w;
            segments_.erase(segments_.begin() + static_cast<std::ptrdiff_t>(i));
        }
    }

    int width_, height_;
    std::vector<Segment> segments_;
};

// Charts at one core texel each, padding included, exceed the atlas area:
// no layout can hold them.
bool cannot_fit_at_all(std::size_t charts, int resolution, int padding) {
    const double cell = 1.0 + padding, bin = static_cast<double>(resolution) + padding;
    return static_cast<double>(charts) * cell * cell > bin * bin;
}

std::string impossible_packing_message(std::size_t charts, int resolution, int padding) {
    return "atlas: cannot pack " + std::to_string(charts) + " charts into a " + std::to_string(resolution) +
           "x" + std::to_string(resolution) + " atlas with " + std::to_string(padding) +
           " texels of padding, even at one texel per chart; use a larger resolution or less padding";
}

// A first guess that fills about this fraction of the atlas with chart rectangles.
constexpr double kInitialFill = 0.7;

double initial_density(const std::vector<glm::dvec2>& sizes, int resolution) {
    double area = 0.0, longest = 0.0;
    for (const glm::dvec2& s : sizes) {
        area += s.x * s.y;
        longest = std::max({longest, s.x, s.y});
    }
    if (area > 0.0) return std::sqrt(kInitialFill * resolution * resolution / area);
    if (longest > 0.0) return 0.25 * resolution / longest;
    return 1.0;
}

}  // namespace

int core_texels(double metres, double density) {
    const double texels = std::ceil(metres * density + kCoreMargin);
    if (!(texels < 1e9)) return 1'000'000'000;
    return std::max(1, static_cast<int>(texels));
}

bool pack_at_density(const std::vector<glm::dvec2>& sizes, double density, int resolution, int padding,
                     std::vector<Placement>& placements) {
    placements.assign(sizes.size(), Placement{});
    // Each chart takes its core plus the padding; the bin is the atlas plus one
    // padding, since only the gaps between charts need it (the core starts
    // floor(padding / 2) into its rectangle; the bin starts that far outside).
    const int bin = resolution + padding;
    for (std::size_t i = 0; i < sizes.size(); ++i) {
        placements[i].core_w = core_texels(sizes[i].x, density);
        placements[i].core_h = core_texels(sizes[i].y, density);
        if (std::max(placements[i].core_w, placements[i].core_h) > resolution) return false;
    }
    // Largest first; ties in input order so the layout is deterministic.
    std::vector<std::size_t> order(sizes.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    auto longer = [&](std::size_t i) { return std::max(placements[i].core_w, placements[i].core_h); };
    auto shorter = [&](std::size_t i) { return std::min(placements[i].core_w, placements[i].core_h); };
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        if (longer(a) != longer(b)) return longer(a) > longer(b);
        if (shorter(a) != shorter(b)) return shorter(a) > shorter(b);
        return a < b;
    });

    Skyline skyline(bin, bin);
    for (std::size_t i : order) {
        Placement& p = placements[i];
        const int w = p.core_w + padding, h = p.core_h + padding;
        Skyline::Spot spot, turned_spot;
        int top = bin + 1;
        const bool upright = skyline.find(w, h, spot, top);
        const bool turned = w != h && skyline.find(h, w, turned_spot, top);
        if (!upright && !turned) return false;
        p.rotated = turned;
        const Skyline::Spot& chosen = turned ? turned_spot : spot;
        skyline.place(chosen, turned ? h : w, turned ? w : h);
        p.x = chosen.x;
        p.y = chosen.y;
    }
    return true;
}

PackedAtlas pack_charts(const std::vector<glm::dvec2>& sizes, int resolution, int padding,
                        const std::function<void(float)>& progress) {
    PackedAtlas result;
    if (sizes.empty()) return result;
    if (cannot_fit_at_all(sizes.size(), resolution, padding) ||
        !pack_at_density(sizes, 0.0, resolution, padding, result.placements))
        throw std::runtime_error(impossible_packing_message(sizes.size(), resolution, padding));

    constexpr int kExpectedSteps = 16;
    int steps = 0;
    std::vector<Placement> trial;
    auto fits = [&](double density) {
        if (progress) progress(std::min(1.0f, static_cast<float>(steps) / kExpectedSteps));
        ++steps;
        if (!pack_at_density(sizes, density, resolution, padding, trial)) return false;
        result.texels_per_meter = density;
        std::swap(result.placements, trial);
        return true;
    };

    // Bracket the largest fitting density between lo (fits) and hi (does not).
    double lo = 0.0, hi = INFINITY, density = initial_density(sizes, resolution);
    for (int i = 0; i < 128 && density > 0.0 && density < 1e30; ++i) {
        if (fits(density)) {
            lo = density;
            if (hi < INFINITY) break;
            density *= 2.0;
        } else {
            hi = density;
            if (lo > 0.0) break;
            density *= 0.5;
        }
    }
    // Then bisect (geometrically) to 0.1 %.
    if (lo > 0.0 && hi < INFINITY) {
        while (hi > lo * 1.001) {
            const double mid = std::sqrt(lo * hi);
            if (fits(mid))
                lo = mid;
            else
                hi = mid;
        }
    }
    // The last fitting layout is in result unless the final trial failed;
    // repack at lo so placements and density agree.
    if (result.texels_per_meter != lo) {
        if (!pack_at_density(sizes, lo, resolution, padding, result.placements))
            throw std::runtime_error("atlas: packing is not repeatable (internal error)");
        result.texels_per_meter = lo;
    }
    if (progress) progress(1.0f);
    return result;
}

}  // namespace lc::atlas_detail
