#include "gi/lightmap_error.h"

#include "engine/log.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lc {

double lightmap_luminance(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

LightmapError lightmap_error(const FloatImage& test, const FloatImage& reference, const std::vector<std::uint8_t>& mask,
                             const LightmapErrorOptions& options) {
    if (test.width != reference.width || test.height != reference.height)
        throw std::invalid_argument(cat("lightmap error: sizes differ (", test.width, "x", test.height, " against reference ",
                                        reference.width, "x", reference.height, ")"));
    const std::size_t n = std::size_t(reference.width) * reference.height;
    if (test.rgba.size() != n * 4 || reference.rgba.size() != n * 4)
        throw std::invalid_argument("lightmap error: an image's pixel data does not match its size");
    if (mask.size() != n)
        throw std::invalid_argument(cat("lightmap error: mask has ", mask.size(), " entries for ", n, " texels"));
    if (!(options.floor_fraction >= 0.0)) throw std::invalid_argument("lightmap error: floor fraction must be >= 0");
    if (std::isnan(options.absolute_floor)) throw std::invalid_argument("lightmap error: the floor is NaN");

    // Two passes: the floor needs the mean reference first.
    LightmapError e;
    std::vector<std::size_t> used;
    double sum_ref = 0.0, sum_test = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        if (!mask[i]) continue;
        const double r = lightmap_luminance(&reference.rgba[4 * i]), t = lightmap_luminance(&test.rgba[4 * i]);
        if (!std::isfinite(r) || !std::isfinite(t)) {
            ++e.non_finite;
            continue;
        }
        used.push_back(i);
        sum_ref += r;
        sum_test += t;
    }
    e.compared = used.size();
    if (used.empty()) return e;
    const double count = double(used.size());
    e.mean_reference = sum_ref / count;
    e.mean_test = sum_test / count;
    e.floor = options.absolute_floor >= 0.0 ? options.absolute_floor : options.floor_fraction * e.mean_reference;
    double sq = 0.0, rel = 0.0, bias = 0.0, se2 = 0.0;
    for (std::size_t i : used) {
        const double se = std::max(0.0, double(reference.rgba[4 * i + 3]));
        se2 += se * se;
        const double r = lightmap_luminance(&reference.rgba[4 * i]), d = lightmap_luminance(&test.rgba[4 * i]) - r;
        sq += d * d;
        bias += d;
        e.max_abs = std::max(e.max_abs, std::abs(d));
        const double denom = std::max(r, e.floor);
        // A reference that is zero everywhere: exact match or infinitely wrong.
        rel += denom > 0.0 ? std::abs(d) / denom : (d == 0.0 ? 0.0 : HUGE_VAL);
    }
    e.rmse = std::sqrt(sq / count);
    e.bias = bias / count;
    e.mean_relative = rel / count;
    e.relative_rmse = e.mean_reference > 0.0 ? e.rmse / e.mean_reference : 0.0;
    e.reference_noise_rms = std::sqrt(se2 / count);
    e.rmse_noise_corrected = std::sqrt(std::max(0.0, (sq - se2) / count));
    e.relative_rmse_noise_corrected = e.mean_reference > 0.0 ? e.rmse_noise_corrected / e.mean_reference : 0.0;
    e.mean_ratio = e.mean_reference > 0.0 ? e.mean_test / e.mean_reference : 0.0;
    return e;
}

bool class_map_has_enclosure(const std::vector<std::uint8_t>& classes) {
    for (std::uint8_t c : classes)
        if (c & (kSurfaceEnclosed | kSurfaceNotEnclosed)) return true;
    return false;
}

std::vector<ClassError> lightmap_error_by_class(const FloatImage& test, const FloatImage& reference,
                                                const std::vector<std::uint8_t>& mask,
                                                const std::vector<std::uint8_t>& classes,
                                                const LightmapErrorOptions& options) {
    if (classes.size() != mask.size())
        throw std::invalid_argument(cat("lightmap error: class map has ", classes.size(), " entries for ", mask.size(), " texels"));
    LightmapErrorOptions per_class = options;
    per_class.absolute_floor = lightmap_error(test, reference, mask, options).floor;
    std::vector<ClassError> out;
    for (const SurfaceClassName& c : kSurfaceClasses) {
        std::vector<std::uint8_t> class_mask(mask.size());
        for (std::size_t i = 0; i < mask.size(); ++i) class_mask[i] = mask[i] && (classes[i] & c.bit);
        out.push_back({c.name, lightmap_error(test, reference, class_mask, per_class)});
    }
    return out;
}

nlohmann::json lightmap_error_json(const LightmapError& e) {
    return {{"compared_texels", e.compared},
            {"non_finite_texels", e.non_finite},
            {"rmse", e.rmse},
            {"relative_rmse", e.relative_rmse},
            {"rmse_noise_corrected", e.rmse_noise_corrected},
            {"relative_rmse_noise_corrected", e.relative_rmse_noise_corrected},
            {"reference_noise_rms", e.reference_noise_rms},
            {"mean_relative_error", e.mean_relative},
            {"max_abs_error", e.max_abs},
            {"bias", e.bias},
            {"mean_ratio", e.mean_ratio},
            {"mean_reference", e.mean_reference},
            {"mean_vct", e.mean_test},
            {"floor", e.floor}};
}

nlohmann::json class_errors_json(const std::vector<ClassError>& errors) {
    nlohmann::json j = nlohmann::json::object();
    for (const ClassError& c : errors) j[c.name] = lightmap_error_json(c.error);
    return j;
}

}  // namespace lc

