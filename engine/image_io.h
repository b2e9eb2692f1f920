// Reading and writing images: PNG (8-bit sRGB) through stb, EXR (linear
// float RGBA) through tinyexr.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace lc {

// Linear float RGBA, rows top to bottom.
struct FloatImage {
    int width = 0, height = 0;
    std::vector<float> rgba;   // width * height * 4
    float* at(int x, int y) { return &rgba[(static_cast<std::size_t>(y) * width + x) * 4]; }
    const float* at(int x, int y) const { return &rgba[(static_cast<std::size_t>(y) * width + x) * 4]; }
};

// 8-bit RGBA, rows top to bottom.
struct ByteImage {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgba;
};

// Display encoding used for every PNG lightcast writes: scale by 2^exposure,
// clamp to [0,1], then the sRGB transfer function. Alpha is written as 255.
ByteImage to_display(const FloatImage& linear, float exposure_ev = 0.0f);

// Writes .png (display-encoded, see to_display) or .exr (linear floats) by
// extension; throws std::runtime_error naming the file.
void write_image(const std::filesystem::path& path, const FloatImage& image, float exposure_ev = 0.0f);
void write_png(const std::filesystem::path& path, const ByteImage& image);
ByteImage read_png(const std::filesystem::path& path);
FloatImage read_exr(const std::filesystem::path& path);

float srgb_to_linear(float c);
float linear_to_srgb(float c);

}  // namespace lc
