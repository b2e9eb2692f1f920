// Image comparison for visual regression tests.
#pragma once

#include "apps/common/experiments.h"
#include "engine/image_io.h"

#include <glm/glm.hpp>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

namespace lc::test {

// PSNR over R, G, B of two 8-bit RGBA frames: +inf when identical, -inf when
// their sizes differ (so every lower bound fails).
inline double psnr_rgb8(const ByteImage& a, const ByteImage& b) {
    if (a.width != b.width || a.height != b.height || a.rgba.size() != b.rgba.size())
        return -std::numeric_limits<double>::infinity();
    double se = 0.0;
    std::size_t count = 0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i) {
        if (i % 4 == 3) continue;
        const double d = double(a.rgba[i]) - double(b.rgba[i]);
        se += d * d;
        ++count;
    }
    const double mse = count ? se / double(count) : 0.0;
    return mse <= 0.0 ? std::numeric_limits<double>::infinity() : 10.0 * std::log10(255.0 * 255.0 / mse);
}

struct ImageDifference {
    double mean_abs = 0.0;         // mean |a - b| over RGB, in 8-bit steps
    double fraction_over = 0.0;    // pixels with any channel differing by more than `threshold`
};

inline ImageDifference compare_images(const ByteImage& a, const ByteImage& b, int threshold) {
    ImageDifference d;
    const std::size_t pixels = static_cast<std::size_t>(a.width) * a.height;
    std::size_t over = 0;
    double sum = 0.0;
    for (std::size_t p = 0; p < pixels; ++p) {
        int worst = 0;
        for (int c = 0; c < 3; ++c) {
            const int diff = std::abs(int(a.rgba[p * 4 + c]) - int(b.rgba[p * 4 + c]));
            sum += diff;
            worst = std::max(worst, diff);
        }
        over += worst > threshold;
    }
    d.mean_abs = sum / (3.0 * pixels);
    d.fraction_over = double(over) / pixels;
    return d;
}

// Mean linear RGB over a rectangle of a float image.
inline glm::vec3 mean_rgb(const FloatImage& img, int x0, int y0, int x1, int y1) {
    glm::dvec3 sum(0.0);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) sum += glm::dvec3(img.at(x, y)[0], img.at(x, y)[1], img.at(x, y)[2]);
    return glm::vec3(sum / double((x1 - x0) * (y1 - y0)));
}

}  // namespace lc::test

namespace lc::test {

// Luminance of a linear RGB image.
inline std::vector<double> luminance_of(const FloatImage& img) {
    std::vector<double> y(static_cast<std::size_t>(img.width) * img.height);
    for (std::size_t i = 0; i < y.size(); ++i)
        y[i] = 0.2126 * img.rgba[i * 4] + 0.7152 * img.rgba[i * 4 + 1] + 0.0722 * img.rgba[i * 4 + 2];
    return y;
}

// Mean SSIM (Wang et al. 2004) of two luminance images over 8x8 windows with
// stride 4, dynamic range taken from the reference image: the experiments' metric.
inline double ssim(const std::vector<double>& a, const std::vector<double>& b, int width, int height) {
    return lc::ssim_of_luminance(a, b, width, height);
}

}  // namespace lc::test
