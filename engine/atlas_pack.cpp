#include "engine/atlas_pack.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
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

// Bottom-left packer on texel masks. Per texel it keeps whether a placed
// chart's footprint, grown by the padding, covers it ("blocked"), and per
// row the length of the free or blocked run starting at each texel, so a scan
// jumps over whole runs.
class FootprintAtlas {
public:
    // One orientation of a chart's footprint: per row the covered span (for
    // the fit test, which treats it as solid) and the exact covered runs (for
    // blocking, so holes inside a chart stay usable).
    struct Shape {
        int w = 0, h = 0;
        std::vector<int> row_begin, row_end;  // per row; begin == end when empty
        struct Run {
            int row, begin, end;
        };
        std::vector<Run> runs;
        int widest_row = 0;
    };

    FootprintAtlas(int width, int height, int padding)
        : width_(width), height_(height), padding_(padding),
          blocked_(static_cast<std::size_t>(width) * height, 0), run_(blocked_.size()),
          row_hint_(static_cast<std::size_t>(width) + 1, 0), longest_run_(static_cast<std::size_t>(height), width),
          longest_run_stale_(static_cast<std::size_t>(height), 0), changed_(static_cast<std::size_t>(height)) {
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) run_[index(x, y)] = static_cast<std::int16_t>(width - x);
    }

    // Lowest spot (by top edge, then x) for the shape with a top below
    // best_top; updates best_top.
    bool find(const Shape& shape, int& best_top, int& out_x, int& out_y) {
        const int f = shape.widest_row;
        const int widest = shape.row_end[f] - shape.row_begin[f];
        const int first_y = std::max(0, first_row_with_run(widest) - f);
        for (int y = first_y; y + shape.h <= height_ && y + shape.h < best_top; ++y) {
            if (!band_may_fit(shape, y)) continue;
            int x = 0;
            while (x + shape.w <= width_) {
                const int next = first_fitting_x(shape, x, y);
                if (next < 0) break;
                if (next == x) {
                    best_top = y + shape.h;
                    out_x = x;
                    out_y = y;
                    return true;
                }
                x = next;
            }
        }
        return false;
    }

    void place(const Shape& shape, int x, int y) {
        // Per row, the span [first, last) newly blocked.
        const int band0 = std::max(0, y - padding_), band1 = std::min(height_, y + shape.h + padding_);
        for (int yy = band0; yy < band1; ++yy) changed_[yy] = {width_, 0};
        std::vector<std::pair<int, int>>& changed = changed_;
        for (const Shape::Run& run : shape.runs) {
            const int x0 = std::max(0, x + run.begin - padding_), x1 = std::min(width_, x + run.end + padding_);
            const int y0 = std::max(0, y + run.row - padding_), y1 = std::min(height_ - 1, y + run.row + padding_);
            for (int yy = y0; yy <= y1; ++yy) {
                std::fill(blocked_.begin() + static_cast<std::ptrdiff_t>(index(x0, yy)),
                          blocked_.begin() + static_cast<std::ptrdiff_t>(index(x1, yy)), 1);
                changed[yy].first = std::min(changed[yy].first, x0);
                changed[yy].second = std::max(changed[yy].second, x1);
            }
        }
        for (int yy = band0; yy < band1; ++yy)
            if (changed[yy].first < changed[yy].second) update_runs(yy, changed[yy].first, changed[yy].second);
    }

private:
    std::size_t index(int x, int y) const { return static_cast<std::size_t>(y) * width_ + x; }

    // Smallest x' >= x0 whose free run in `row` is at least len, or -1.
    int next_free_run(int row, int x0, int len) const {
        const std::int16_t* r = &run_[index(0, row)];
        for (int x = x0; x + len <= width_;) {
            const int v = r[x];
            if (v >= len) return x;
            x += v > 0 ? v : -v;
        }
        return -1;
    }

    // x itself when every row of the shape fits at (x, y); otherwise the
    // next x worth trying, or -1 when no x in this row band can work.
    // The row that last rejected a position is tried first: neighbouring
    // positions tend to fail on the same row.
    int first_fitting_x(const Shape& shape, int x, int y) {
        auto check = [&](int r) {
            const int len = shape.row_end[r] - shape.row_begin[r];
            if (len == 0) return x;
            const int at = next_free_run(y + r, x + shape.row_begin[r], len);
            return at < 0 ? -1 : at - shape.row_begin[r];
        };
        if (last_rejecting_row_ >= shape.h) last_rejecting_row_ = shape.widest_row;
        int next = check(last_rejecting_row_);
        if (next != x) return next;
        for (int r = 0; r < shape.h; ++r) {
            next = check(r);
            if (next != x) {
                last_rejecting_row_ = r;
                return next;
            }
        }
        return x;
    }

    // Cheap rejection of a row band from cached longest runs of a few rows.
    bool band_may_fit(const Shape& shape, int y) {
        for (int r : {shape.widest_row, 0, shape.h - 1, shape.h / 2}) {
            const int len = shape.row_end[r] - shape.row_begin[r];
            if (longest_free_run(y + r) < len) return false;
        }
        return true;
    }

    // Longest free run of a row, rescanned only after the row changed.
    int longest_free_run(int row) {
        if (longest_run_stale_[row]) {
            int longest = 0;
            const std::int16_t* r = &run_[index(0, row)];
            for (int x = 0; x < width_;) {
                const int v = r[x];
                if (v > 0) longest = std::max(longest, v);
                x += v > 0 ? v : -v;
            }
            longest_run_[row] = longest;
            longest_run_stale_[row] = 0;
        }
        return longest_run_[row];
    }


    // First row that can hold a free run of len; rows only fill up, so the
    // answer only moves up and is remembered per length.
    int first_row_with_run(int len) {
        int& y = row_hint_[static_cast<std::size_t>(std::min(len, width_))];
        while (y < height_ && longest_free_run(y) < len) ++y;
        return y;
    }

    // Recomputes run lengths of `row` after texels in [x0, x1) were blocked:
    // a run length depends only on texels to its right, so walk left from x1
    // until the values stop changing.
    void update_runs(int row, int x0, int x1) {
        longest_run_stale_[row] = 1;
        std::int16_t* r = &run_[index(0, row)];
        const std::uint8_t* b = &blocked_[index(0, row)];
        for (int x = x1 - 1; x >= 0; --x) {
            const bool right_same = x + 1 < width_ && b[x + 1] == b[x];
            const int v = b[x] ? (right_same ? r[x + 1] - 1 : -1) : (right_same ? r[x + 1] + 1 : 1);
            if (x < x0 && v == r[x]) break;
            r[x] = static_cast<std::int16_t>(v);
        }
    }

    int width_, height_, padding_;
    std::vector<std::uint8_t> blocked_;
    std::vector<std::int16_t> run_;  // > 0: free run length from here; < 0: blocked run length
    std::vector<int> row_hint_;
    std::vector<int> longest_run_;
    std::vector<std::uint8_t> longest_run_stale_;
    std::vector<std::pair<int, int>> changed_;
    int last_rejecting_row_ = 0;
};

FootprintAtlas::Shape turned_shape(const std::vector<std::uint8_t>& cells, int core_w, int core_h, int turns) {
    Placement unplaced;
    unplaced.core_w = core_w;
    unplaced.core_h = core_h;
    unplaced.turns = turns;
    FootprintAtlas::Shape shape;
    shape.w = turns % 2 ? core_h : core_w;
    shape.h = turns % 2 ? core_w : core_h;
    std::vector<std::uint8_t> turned(static_cast<std::size_t>(shape.w) * shape.h, 0);
    for (int j = 0; j < core_h; ++j)
        for (int i = 0; i < core_w; ++i)
            if (cells[static_cast<std::size_t>(j) * core_w + i]) {
                const glm::ivec2 t = placed_texel(unplaced, i, j);
                turned[static_cast<std::size_t>(t.y) * shape.w + t.x] = 1;
            }
    shape.row_begin.assign(static_cast<std::size_t>(shape.h), 0);
    shape.row_end.assign(static_cast<std::size_t>(shape.h), 0);
    int widest = -1;
    for (int y = 0; y < shape.h; ++y) {
        const std::uint8_t* row = &turned[static_cast<std::size_t>(y) * shape.w];
        for (int x = 0; x < shape.w;) {
            if (!row[x]) {
                ++x;
                continue;
            }
            int end = x;
            while (end < shape.w && row[end]) ++end;
            shape.runs.push_back({y, x, end});
            if (shape.row_begin[y] == shape.row_end[y]) shape.row_begin[y] = x;
            shape.row_end[y] = end;
            x = end;
        }
        if (shape.row_end[y] - shape.row_begin[y] > widest) {
            widest = shape.row_end[y] - shape.row_begin[y];
            shape.widest_row = y;
        }
    }
    return shape;
}

bool same_shape(const FootprintAtlas::Shape& a, const FootprintAtlas::Shape& b) {
    if (a.w != b.w || a.h != b.h || a.runs.size() != b.runs.size()) return false;
    for (std::size_t i = 0; i < a.runs.size(); ++i)
        if (a.runs[i].row != b.runs[i].row || a.runs[i].begin != b.runs[i].begin || a.runs[i].end != b.runs[i].end)
            return false;
    return true;
}

// Packing result meaning "some chart fits nowhere".
constexpr int kDoesNotFit = std::numeric_limits<int>::max();

// Largest first; ties in input order so the layout is deterministic.
std::vector<std::size_t> largest_first(const std::vector<Placement>& placements,
                                       const std::vector<std::size_t>& second_key) {
    std::vector<std::size_t> order(placements.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    auto longer = [&](std::size_t i) { return std::max(placements[i].core_w, placements[i].core_h); };
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        if (longer(a) != longer(b)) return longer(a) > longer(b);
        if (second_key[a] != second_key[b]) return second_key[a] > second_key[b];
        return a < b;
    });
    return order;
}

// Packs footprints into a resolution-wide bin of bin_height rows; returns
// the highest core top used, or kDoesNotFit.
int pack_footprints(const FootprintFn& footprint, double density, int resolution, int bin_height, int padding,
                    std::vector<Placement>& placements) {
    std::vector<std::vector<std::uint8_t>> masks(placements.size());
    std::vector<std::size_t> covered(placements.size(), 0);
    for (std::size_t i = 0; i < placements.size(); ++i) {
        Placement& p = placements[i];
        footprint(i, density, p.core_w, p.core_h, masks[i]);
        for (std::uint8_t c : masks[i]) covered[i] += c;
        if (covered[i] == 0) masks[i][0] = 1, covered[i] = 1;  // cannot happen; keeps the packer total
    }
    FootprintAtlas atlas(resolution, bin_height, padding);
    std::array<FootprintAtlas::Shape, 4> shapes;
    int used = 0;
    for (std::size_t i : largest_first(placements, covered)) {
        Placement& p = placements[i];
        int best_top = bin_height + 1, best_turns = -1, best_x = 0, best_y = 0;
        for (int turns = 0; turns < 4; ++turns) {
            shapes[turns] = turned_shape(masks[i], p.core_w, p.core_h, turns);
            bool repeated = false;
            for (int earlier = 0; earlier < turns && !repeated; ++earlier)
                repeated = same_shape(shapes[earlier], shapes[turns]);
            int x = 0, y = 0;
            if (!repeated && atlas.find(shapes[turns], best_top, x, y)) best_turns = turns, best_x = x, best_y = y;
        }
        if (best_turns < 0) return kDoesNotFit;
        atlas.place(shapes[best_turns], best_x, best_y);
        p.turns = best_turns;
        p.x = best_x;
        p.y = best_y;
        used = std::max(used, best_top);
    }
    return used;
}

// Bounding rectangles, each grown by the padding, on a bin one padding wider
// than the atlas: only the gaps between charts need it (the core starts
// floor(padding / 2) into its rectangle; the bin starts that far outside).
// Returns the highest core top used, or kDoesNotFit.
int pack_rectangles(int resolution, int bin_height, int padding, std::vector<Placement>& placements) {
    const int bin_w = resolution + padding, bin_h = bin_height + padding;
    std::vector<std::size_t> shorter(placements.size());
    for (std::size_t i = 0; i < placements.size(); ++i)
        shorter[i] = static_cast<std::size_t>(std::min(placements[i].core_w, placements[i].core_h));
    Skyline skyline(bin_w, bin_h);
    int used = 0;
    for (std::size_t i : largest_first(placements, shorter)) {
        Placement& p = placements[i];
        const int w = p.core_w + padding, h = p.core_h + padding;
        Skyline::Spot spot, turned_spot;
        int top = bin_h + 1;
        const bool upright = skyline.find(w, h, spot, top);
        const bool turned = w != h && skyline.find(h, w, turned_spot, top);
        if (!upright && !turned) return kDoesNotFit;
        p.turns = turned ? 1 : 0;
        const Skyline::Spot& chosen = turned ? turned_spot : spot;
        skyline.place(chosen, turned ? h : w, turned ? w : h);
        p.x = chosen.x;
        p.y = chosen.y;
        used = std::max(used, top - padding);
    }
    return used;
}

// Packs at one density into a bin taller than the atlas, so a layout that
// does not fit still tells how far it overflows (which guides the search).
// Returns the highest core top used, or kDoesNotFit.
int packed_height(const std::vector<glm::dvec2>& sizes, const FootprintFn& footprint, double density,
                  int resolution, int padding, std::vector<Placement>& placements) {
    placements.assign(sizes.size(), Placement{});
    for (std::size_t i = 0; i < sizes.size(); ++i) {
        placements[i].core_w = core_texels(sizes[i].x, density);
        placements[i].core_h = core_texels(sizes[i].y, density);
        if (std::max(placements[i].core_w, placements[i].core_h) > resolution) return kDoesNotFit;
    }
    const int bin_height = resolution + resolution / 2;
    if (footprint && resolution <= kMaxFootprintPackerResolution)
        return pack_footprints(footprint, density, resolution, bin_height, padding, placements);
    return pack_rectangles(resolution, bin_height, padding, placements);
}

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

// The search stops when the bracket is this narrow (a ratio of densities).
constexpr double kDensityPrecision = 1.0025;
constexpr int kMaxSearchSteps = 40;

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

glm::ivec2 placed_texel(const Placement& place, int i, int j) {
    const int w = place.core_w, h = place.core_h;
    switch (place.turns & 3) {
        case 1: return {place.x + h - 1 - j, place.y + i};
        case 2: return {place.x + w - 1 - i, place.y + h - 1 - j};
        case 3: return {place.x + j, place.y + w - 1 - i};
        default: return {place.x + i, place.y + j};
    }
}

glm::dvec2 placed_point(const Placement& place, const glm::dvec2& q) {
    const double w = place.core_w, h = place.core_h;
    switch (place.turns & 3) {
        case 1: return {place.x + h - q.y, place.y + q.x};
        case 2: return {place.x + w - q.x, place.y + h - q.y};
        case 3: return {place.x + q.y, place.y + w - q.x};
        default: return {place.x + q.x, place.y + q.y};
    }
}

bool pack_at_density(const std::vector<glm::dvec2>& sizes, const FootprintFn& footprint, double density,
                     int resolution, int padding, std::vector<Placement>& placements) {
    return packed_height(sizes, footprint, density, resolution, padding, placements) <= resolution;
}

PackedAtlas pack_charts(const std::vector<glm::dvec2>& sizes, const FootprintFn& footprint, int resolution,
                        int padding, const std::function<void(float)>& progress, double start_density) {
    PackedAtlas result;
    if (sizes.empty()) return result;
    if (cannot_fit_at_all(sizes.size(), resolution, padding) ||
        !pack_at_density(sizes, footprint, 0.0, resolution, padding, result.placements))
        throw std::runtime_error(impossible_packing_message(sizes.size(), resolution, padding));

    // Search between lo (fits) and hi (does not). The used height grows about
    // with the charts' area, so density * sqrt(resolution / height) is a good
    // next guess; the bracket keeps it safe where that guess is poor.
    double lo = 0.0, hi = INFINITY;
    double density = start_density > 0.0 ? start_density : initial_density(sizes, resolution);
    std::vector<Placement> trial;
    // A repack after a few charts were split: keep the density when it still fits.
    if (start_density > 0.0 &&
        packed_height(sizes, footprint, start_density, resolution, padding, trial) <= resolution) {
        result.texels_per_meter = start_density;
        result.placements = std::move(trial);
        if (progress) progress(1.0f);
        return result;
    }
    for (int step = 0; step < kMaxSearchSteps; ++step) {
        if (progress) progress(static_cast<float>(step) / kMaxSearchSteps);
        const int height = packed_height(sizes, footprint, density, resolution, padding, trial);
        if (height <= resolution) {
            lo = density;
            result.texels_per_meter = density;
            std::swap(result.placements, trial);
        } else {
            hi = density;
        }
        if (hi <= lo * kDensityPrecision) break;
        double next = height == kDoesNotFit ? density * 0.5
                                            : density * std::sqrt(static_cast<double>(resolution) / height);
        if (height <= resolution) next = std::max(next, density * kDensityPrecision);
        if (!(next > lo && next < hi)) next = hi < INFINITY ? (lo > 0.0 ? std::sqrt(lo * hi) : 0.5 * hi) : 2.0 * lo;
        density = next;
    }
    if (progress) progress(1.0f);
    return result;
}

}  // namespace lc::atlas_detail
