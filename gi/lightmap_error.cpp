#include "gi/lightmap_error.h"

#include "engine/log.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lc {

double lightmap_luminance(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

namespace {

// Throws std::invalid_argument naming what differs; returns the texel count.
std::size_t check_sizes(const FloatImage& test, const FloatImage& reference, const std::vector<std::uint8_t>& mask) {
    if (test.width != reference.width || test.height != reference.height)
        throw std::invalid_argument(cat("lightmap error: sizes differ (", test.width, "x", test.height, " against reference ",
                                        reference.width, "x", reference.height, ")"));
    const std::size_t n = std::size_t(reference.width) * reference.height;
    if (test.rgba.size() != n * 4 || reference.rgba.size() != n * 4)
        throw std::invalid_argument("lightmap error: an image's pixel data does not match its size");
    if (mask.size() != n)
        throw std::invalid_argument(cat("lightmap error: mask has ", mask.size(), " entries for ", n, " texels"));
    return n;
}

}  // namespace

LightmapError lightmap_error(const FloatImage& test, const FloatImage& reference, const std::vector<std::uint8_t>& mask,
                             const LightmapErrorOptions& options) {
    const std::size_t n = check_sizes(test, reference, mask);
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

FloatImage lightmap_error_map(const FloatImage& test, const FloatImage& reference, const std::vector<std::uint8_t>& mask,
                              double floor) {
    check_sizes(test, reference, mask);
    FloatImage map;
    map.width = reference.width;
    map.height = reference.height;
    map.rgba.assign(reference.rgba.size(), 0.0f);
    for (std::size_t i = 0; i < mask.size(); ++i) {
        if (!mask[i]) continue;
        const double r = lightmap_luminance(&reference.rgba[4 * i]), t = lightmap_luminance(&test.rgba[4 * i]);
        const double d = (t - r) / std::max(r, floor);
        if (!std::isfinite(d)) continue;
        map.rgba[4 * i] = static_cast<float>(std::max(d, 0.0));
        map.rgba[4 * i + 2] = static_cast<float>(std::max(-d, 0.0));
    }
    return map;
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

namespace {

// The client's specular for reflection direction r: lc_specular_directional.
double directional_specular(double y, glm::vec3 u, glm::vec3 n, glm::vec3 r, float cap_mean) {
    return y * std::max(1.0 + double(glm::dot(u, cap_mean * r - (2.0f / 3.0f) * n)), 0.0);
}

}  // namespace

DirectionError direction_error(const FloatImage& test, const FloatImage& reference, const FloatImage& anchor,
                               const std::vector<std::uint8_t>& mask, const std::vector<DirectionTexel>& texels,
                               float tan_half) {
    if (test.width != reference.width || test.height != reference.height || anchor.width != reference.width ||
        anchor.height != reference.height || mask.size() != std::size_t(reference.width) * reference.height)
        throw std::invalid_argument("direction_error: the direction textures, the anchor and the mask differ in size");
    DirectionError e;
    e.tan_half = tan_half;
    const float cap_mean = 0.5f * (1.0f + 1.0f / std::sqrt(1.0f + tan_half * tan_half));
    // 4 x 8 cosine-distributed directions (midpoints) in the texel's tangent frame.
    std::vector<glm::vec3> local;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 8; ++j) {
            const double u1 = (i + 0.5) / 4.0, u2 = (j + 0.5) / 8.0, r = std::sqrt(u1), phi = 6.283185307179586 * u2;
            local.emplace_back(float(r * std::cos(phi)), float(r * std::sin(phi)), float(std::sqrt(1.0 - u1)));
        }
    double along2 = 0.0, across2 = 0.0, spec2 = 0.0, none2 = 0.0, spec_ref = 0.0;
    std::size_t samples = 0;
    for (const DirectionTexel& t : texels) {
        if (t.x < 0 || t.y < 0 || t.x >= reference.width || t.y >= reference.height) continue;
        if (!mask[std::size_t(t.y) * reference.width + t.x]) continue;
        const float* a = test.at(t.x, t.y);
        const float* b = reference.at(t.x, t.y);
        const glm::vec3 ut(a[0], a[1], a[2]), ur(b[0], b[1], b[2]);
        const double y = lightmap_luminance(anchor.at(t.x, t.y));
        if (!std::isfinite(ut.x + ut.y + ut.z) || !std::isfinite(ur.x + ur.y + ur.z) || !std::isfinite(y)) continue;
        const glm::vec3 n = glm::normalize(t.normal);
        const glm::vec3 d = ut - ur;
        const double along = glm::dot(d, n);
        along2 += along * along;
        e.along_bias += along;
        across2 += glm::dot(d - float(along) * n, d - float(along) * n);
        e.mean_test_length += glm::length(ut);
        e.mean_reference_length += glm::length(ur);
        const glm::vec3 tangent = glm::normalize(std::abs(n.z) < 0.9f ? glm::cross(n, glm::vec3(0, 0, 1)) : glm::cross(n, glm::vec3(1, 0, 0)));
        const glm::vec3 bitangent = glm::cross(n, tangent);
        for (const glm::vec3& q : local) {
            const glm::vec3 r = q.x * tangent + q.y * bitangent + q.z * n;
            const double sr = directional_specular(y, ur, n, r, cap_mean);
            const double st = directional_specular(y, ut, n, r, cap_mean);
            const double s0 = directional_specular(y, glm::vec3(0.0f), n, r, cap_mean);
            spec2 += (st - sr) * (st - sr);
            none2 += (s0 - sr) * (s0 - sr);
            spec_ref += sr;
            ++samples;
        }
        ++e.compared;
    }
    if (e.compared == 0) return e;
    const double n = double(e.compared);
    e.along_rms = std::sqrt(along2 / n);
    e.along_bias /= n;
    e.across_rms = std::sqrt(across2 / n);
    e.mean_test_length /= n;
    e.mean_reference_length /= n;
    const double mean_spec = spec_ref / double(samples);
    if (mean_spec > 0.0) {
        e.specular_relative_rmse = std::sqrt(spec2 / double(samples)) / mean_spec;
        e.no_gradient_relative_rmse = std::sqrt(none2 / double(samples)) / mean_spec;
    }
    return e;
}

nlohmann::json direction_error_json(const DirectionError& e) {
    return {{"compared", e.compared},
            {"along_normal_rms", e.along_rms},
            {"along_normal_bias", e.along_bias},
            {"across_normal_rms", e.across_rms},
            {"mean_test_length", e.mean_test_length},
            {"mean_reference_length", e.mean_reference_length},
            {"specular_relative_rmse", e.specular_relative_rmse},
            {"no_gradient_specular_relative_rmse", e.no_gradient_relative_rmse},
            {"specular_cap_tan", e.tan_half}};
}

}  // namespace lc
