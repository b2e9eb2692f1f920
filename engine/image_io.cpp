#include "engine/image_io.h"

#include "engine/atomic_file.h"
#include "engine/log.h"

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>
#include <tinyexr.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <vector>
#include <stdexcept>

namespace lc {

float srgb_to_linear(float c) {
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

float linear_to_srgb(float c) {
    return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

ByteImage to_display(const FloatImage& linear, float exposure_ev) {
    ByteImage out;
    out.width = linear.width;
    out.height = linear.height;
    out.rgba.resize(linear.rgba.size());
    const float scale = std::exp2(exposure_ev);
    for (std::size_t i = 0; i < linear.rgba.size(); ++i) {
        if (i % 4 == 3) { out.rgba[i] = 255; continue; }
        float v = linear.rgba[i] * scale;
        v = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
        out.rgba[i] = static_cast<std::uint8_t>(std::lround(linear_to_srgb(v) * 255.0f));
    }
    return out;
}

void write_png(const std::filesystem::path& path, const ByteImage& image) {
    // Encoded in memory, then written with every error checked (stb's own
    // file writer ignores a short write).
    std::vector<char> png;
    const auto append = [](void* context, void* data, int size) {
        auto* out = static_cast<std::vector<char>*>(context);
        out->insert(out->end(), static_cast<char*>(data), static_cast<char*>(data) + size);
    };
    if (!stbi_write_png_to_func(append, &png, image.width, image.height, 4, image.rgba.data(), image.width * 4))
        throw std::runtime_error(cat(path.string(), ": cannot encode PNG"));
    write_bytes_atomically(path, png);
}

void write_image(const std::filesystem::path& path, const FloatImage& image, float exposure_ev) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (ext == ".png") {
        write_png(path, to_display(image, exposure_ev));
    } else if (ext == ".exr") {
        write_file_atomically(path, [&](const std::filesystem::path& temporary) {
            const char* err = nullptr;
            errno = 0;
            if (SaveEXR(image.rgba.data(), image.width, image.height, 4, /*fp16=*/0, temporary.c_str(), &err) !=
                TINYEXR_SUCCESS) {
                std::string msg = err ? err : "unknown error";
                if (err) FreeEXRErrorMessage(err);
                if (errno) msg += cat(" (", std::strerror(errno), ")");
                throw std::runtime_error(cat(path.string(), ": cannot write EXR: ", msg));
            }
        });
    } else {
        throw std::runtime_error(cat(path.string(), ": unknown image type (use .png or .exr)"));
    }
}

ByteImage read_png(const std::filesystem::path& path) {
    int w = 0, h = 0, c = 0;
    unsigned char* data = stbi_load(path.c_str(), &w, &h, &c, 4);
    if (!data) throw std::runtime_error(cat(path.string(), ": cannot read image (", stbi_failure_reason(), ")"));
    ByteImage img;
    img.width = w;
    img.height = h;
    img.rgba.assign(data, data + static_cast<std::size_t>(w) * h * 4);
    stbi_image_free(data);
    return img;
}

FloatImage read_exr(const std::filesystem::path& path) {
    float* data = nullptr;
    int w = 0, h = 0;
    const char* err = nullptr;
    if (LoadEXR(&data, &w, &h, path.c_str(), &err) != TINYEXR_SUCCESS) {
        std::string msg = err ? err : "unknown error";
        if (err) FreeEXRErrorMessage(err);
        throw std::runtime_error(cat(path.string(), ": cannot read EXR: ", msg));
    }
    FloatImage img;
    img.width = w;
    img.height = h;
    img.rgba.assign(data, data + static_cast<std::size_t>(w) * h * 4);
    std::free(data);
    return img;
}

}  // namespace lc
