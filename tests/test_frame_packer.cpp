// The GPU packer (streaming/gpu_frame_packer.h) against pack_lightmap: the
// same textures give the same frame, byte for byte, in both layouts, on the
// hard values (NaN, infinities, negatives, the codes' midpoints, overflow).
#include "streaming/gpu_frame_packer.h"
#include "tests/gl_fixture.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

using namespace lc;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN(), kInf = std::numeric_limits<float>::infinity();

Texture upload(const FloatImage& img, GLenum format) {
    Texture t = Texture::create(GL_TEXTURE_2D);
    glTextureStorage2D(t.id(), 1, format, img.width, img.height);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTextureSubImage2D(t.id(), 0, 0, 0, img.width, img.height, GL_RGBA, GL_FLOAT, img.rgba.data());
    return t;
}

// What the texture holds, as the server's CPU path read it (half floats
// widened exactly).
FloatImage read_back(const Texture& t, int n) {
    FloatImage img;
    img.width = img.height = n;
    img.rgba.resize(std::size_t(n) * n * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(t.id(), 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(img.rgba.size() * sizeof(float)), img.rgba.data());
    return img;
}

// Random HDR values over ten decades, with every hard value somewhere.
FloatImage hdr_lightmap(int n, const ToneCurve& curve, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> decade(-6.0f, 4.0f);
    const std::array<float, 255> mid = tone_code_midpoints(curve);
    std::vector<float> special = {0.0f, -0.0f, -1.0f, kNaN, kInf, -kInf, curve.white, 2.0f * curve.white, 1e30f,
                                  std::numeric_limits<float>::denorm_min()};
    for (float m : mid) {   // each midpoint, and the floats either side of it
        special.push_back(m);
        special.push_back(std::nextafter(m, 0.0f));
        special.push_back(std::nextafter(m, kInf));
    }
    FloatImage img;
    img.width = img.height = n;
    img.rgba.resize(std::size_t(n) * n * 4);
    for (std::size_t i = 0; i < img.rgba.size(); ++i)
        img.rgba[i] = i < special.size() * 4 && i % 4 != 0 ? special[i / 4] : std::pow(10.0f, decade(rng));
    return img;
}

FloatImage gradients(int n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-5.0f, 5.0f);
    const std::vector<float> special = {0.0f, -0.0f, kNaN, kInf, -kInf, kDirectionRange, -kDirectionRange, 1e9f, -1e9f,
                                        0.5f * kDirectionRange / 127.0f, -0.5f * kDirectionRange / 127.0f,
                                        1.5f * kDirectionRange / 127.0f, 2.5f * kDirectionRange / 127.0f};
    FloatImage img;
    img.width = img.height = n;
    img.rgba.resize(std::size_t(n) * n * 4);
    for (std::size_t i = 0; i < img.rgba.size(); ++i) img.rgba[i] = i < special.size() ? special[i] : u(rng);
    return img;
}

std::size_t differing_bytes(const ByteImage& a, const ByteImage& b) {
    REQUIRE(a.width == b.width);
    REQUIRE(a.height == b.height);
    REQUIRE(a.rgba.size() == b.rgba.size());
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i) n += a.rgba[i] != b.rgba[i];
    return n;
}

}  // namespace

TEST_CASE("the GPU packer makes pack_lightmap's frame, byte for byte", "[codec][gl]") {
    test::gl_context();
    const int n = 64;
    ToneCurve curve;
    curve.exposure = 37.5f;
    curve.white = 12.0f;
    GpuFramePacker packer(n);
    for (GLenum format : {GL_RGBA32F, GL_RGBA16F}) {
        INFO("format " << (format == GL_RGBA32F ? "RGBA32F" : "RGBA16F"));
        const Texture rgb = upload(hdr_lightmap(n, curve, 1), format);
        const Texture alpha = upload(hdr_lightmap(n, curve, 2), format);
        const Texture direction = upload(gradients(n, 3), format);
        const FloatImage rgb_cpu = read_back(rgb, n), alpha_cpu = read_back(alpha, n), dir_cpu = read_back(direction, n);

        // The view layout with another texture's A (a client's own specular part).
        FloatImage combined = rgb_cpu;
        for (std::size_t i = 3; i < combined.rgba.size(); i += 4) combined.rgba[i] = alpha_cpu.rgba[i];
        const ByteImage view = packer.pack(rgb.id(), alpha.id(), 0, curve, FrameLayout::RgbLeftAlphaRight);
        CHECK(differing_bytes(view, pack_lightmap(combined, curve)) == 0);
        // The shared view stream: A of the same texture.
        CHECK(differing_bytes(packer.pack(rgb.id(), rgb.id(), 0, curve, FrameLayout::RgbLeftAlphaRight),
                              pack_lightmap(rgb_cpu, curve)) == 0);
        // directional_l1: the gradient's codes on the right.
        CHECK(differing_bytes(packer.pack(rgb.id(), 0, direction.id(), curve, FrameLayout::DirectionalL1),
                              pack_lightmap(rgb_cpu, curve, &dir_cpu)) == 0);
        // Another curve on the same packer: the codes follow it.
        ToneCurve other;
        CHECK(differing_bytes(packer.pack(rgb.id(), rgb.id(), 0, other, FrameLayout::RgbLeftAlphaRight),
                              pack_lightmap(rgb_cpu, other)) == 0);
    }
}

TEST_CASE("the GPU packer refuses what the codec refuses", "[codec][gl]") {
    test::gl_context();
    CHECK_THROWS_WITH(GpuFramePacker(15), Catch::Contains("must be even"));
    CHECK_THROWS_WITH(GpuFramePacker(8), Catch::Contains("16..4096"));
    GpuFramePacker packer(16);
    CHECK_THROWS_WITH(packer.pack(0, 0, 0, ToneCurve{}, FrameLayout::DirectionalL1), Catch::Contains("direction texture"));
    ToneCurve bad;
    bad.white = -1.0f;
    CHECK_THROWS_WITH(packer.pack(0, 0, 0, bad, FrameLayout::RgbLeftAlphaRight), Catch::Contains("white > 0"));
}
