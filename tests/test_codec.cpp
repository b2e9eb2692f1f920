// The lightmap codec (streaming/lightmap_codec.h): the tone curve, the frame
// layout, and the H.264 stream decoded back with libavcodec.
#include "streaming/lightmap_codec.h"
#include "tests/h264_decoder.h"
#include "tests/image_compare.h"

#include <catch2/catch.hpp>

#include <iostream>

#include <random>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavutil/frame.h>
#include <libavutil/pixfmt.h>
}

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

using namespace lc;
using lc::test::Decoder;
using lc::test::psnr_rgb8;

namespace {

// A smooth HDR lightmap: gradients 0..~8 per channel, a bright spot up to
// ~40 that moves with t, and a specular luminance in A.
FloatImage synthetic_lightmap(int n, float t = 0.0f) {
    FloatImage img;
    img.width = img.height = n;
    img.rgba.resize(std::size_t(n) * n * 4);
    const float sx = 0.3f + 0.2f * t, sy = 0.6f - 0.1f * t;
    for (int y = 0; y < n; ++y) {
        for (int x = 0; x < n; ++x) {
            const float u = (x + 0.5f) / n, v = (y + 0.5f) / n;
            const float d2 = (u - sx) * (u - sx) + (v - sy) * (v - sy);
            const float spot = 40.0f * std::exp(-d2 / 0.004f);
            float* p = img.at(x, y);
            p[0] = 8.0f * u * u + spot;
            p[1] = 4.0f * v + 0.5f * std::sin(6.0f * u + t) + 0.5f + spot;
            p[2] = 0.05f + 2.0f * u * v + 0.8f * spot;
            p[3] = 3.0f * (1.0f - v) * u + 0.5f * spot;
        }
    }
    return img;
}

// NAL unit types of an Annex-B byte stream, in order.
std::vector<int> nal_types(const std::vector<std::uint8_t>& au) {
    std::vector<int> types;
    for (std::size_t i = 0; i + 3 < au.size(); ++i) {
        if (au[i] == 0 && au[i + 1] == 0 && au[i + 2] == 1) {
            types.push_back(au[i + 3] & 0x1f);
            i += 2;
        }
    }
    return types;
}

bool has(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }
std::ptrdiff_t index_of(const std::vector<int>& v, int x) {
    auto it = std::find(v.begin(), v.end(), x);
    return it == v.end() ? -1 : it - v.begin();
}

double psnr_from_mse(double mse, double peak) {
    return mse <= 0.0 ? std::numeric_limits<double>::infinity() : 10.0 * std::log10(peak * peak / mse);
}

// PSNR over all four channels in curve space (peak 1).
double psnr_curve(const FloatImage& a, const FloatImage& b, const ToneCurve& curve) {
    REQUIRE(a.rgba.size() == b.rgba.size());
    double se = 0.0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i) {
        const double d = double(curve.encode(a.rgba[i])) - double(curve.encode(b.rgba[i]));
        se += d * d;
    }
    return psnr_from_mse(se / double(a.rgba.size()), 1.0);
}

// libavcodec's H.264 decoder, one access unit in, one picture out.
}  // namespace

TEST_CASE("tone curve round-trips and clamps", "[codec]") {
    for (const ToneCurve curve : {ToneCurve{}, ToneCurve{4.0f, 16.0f}, ToneCurve{0.25f, 65504.0f}}) {
        CHECK(curve.encode(0.0f) == 0.0f);
        CHECK(curve.encode(curve.white) == 1.0f);
        CHECK(curve.decode(0.0f) == 0.0f);
        CHECK(curve.decode(1.0f) == curve.white);
        float prev = -1.0f;
        for (int i = 0; i <= 4000; ++i) {
            // Linear and geometric sweeps of [0, white].
            const float l = i <= 2000 ? curve.white * float(i) / 2000.0f
                                      : curve.white * std::pow(2.0f, -24.0f * float(i - 2000) / 2000.0f);
            const float v = curve.encode(l);
            REQUIRE(v >= 0.0f);
            REQUIRE(v <= 1.0f);
            if (i <= 2000) {
                REQUIRE(v >= prev);   // monotonic
                prev = v;
            }
            const float back = curve.decode(v);
            INFO("exposure " << curve.exposure << " white " << curve.white << " L " << l << " back " << back);
            REQUIRE(std::abs(back - l) <= 4e-6f * l + 1e-30f);
        }
        CHECK(curve.encode(curve.white * 2.0f) == 1.0f);
        CHECK(curve.encode(65000.0f * 10.0f) == 1.0f);
        CHECK(curve.encode(std::numeric_limits<float>::infinity()) == 1.0f);
        CHECK(curve.encode(std::numeric_limits<float>::quiet_NaN()) == 0.0f);
        CHECK(curve.encode(-1.0f) == 0.0f);
        CHECK(curve.encode(-std::numeric_limits<float>::infinity()) == 0.0f);
        CHECK(curve.decode(2.0f) == curve.white);
        CHECK(curve.decode(-0.5f) == 0.0f);
    }
    CHECK_THROWS_AS((ToneCurve{0.0f, 64.0f}.validate()), std::runtime_error);
    CHECK_THROWS_AS((ToneCurve{1.0f, -1.0f}.validate()), std::runtime_error);
}

TEST_CASE("a fitted tone curve keeps dim lightmaps precise", "[codec]") {
    // A lightmap like builtin:cornell's: indirect light around 0.03 with a
    // few bright texels, and empty (zero) texels between charts.
    FloatImage lm;
    lm.width = lm.height = 64;
    lm.rgba.assign(64 * 64 * 4, 0.0f);
    std::mt19937 rng(5);
    std::lognormal_distribution<float> value(std::log(0.03f), 0.8f);
    for (std::size_t i = 0; i < lm.rgba.size(); ++i)
        if ((i / 4) % 7 != 0) lm.rgba[i] = std::min(value(rng), 2.0f);
    const ToneCurve fitted = fit_tone_curve(lm);
    INFO("fitted " << fitted.json());
    CHECK(fitted.exposure > 100.0f);
    CHECK(fitted.white >= 2.0f);   // headroom above the brightest values
    // Worst relative 8-bit round trip error between a tenth of the median and the brightest value.
    auto worst = [&](const ToneCurve& c) {
        double w = 0.0;
        for (float l = 0.003f; l <= 2.0f; l *= 1.05f) {
            const float back = c.decode(std::round(c.encode(l) * 255.0f) / 255.0f);
            w = std::max(w, std::abs(back - l) / double(l));
        }
        return w;
    };
    const double fitted_error = worst(fitted), default_error = worst(ToneCurve{});
    std::cout << "8-bit round trip, worst relative error over [0.003, 2]: fitted curve " << fitted_error
              << ", default curve " << default_error << "\n";
    CHECK(fitted_error < 0.05);
    CHECK(default_error > 0.5);   // the default spends almost no codes down there
    // Nothing to fit: the defaults.
    FloatImage dark = lm;
    std::fill(dark.rgba.begin(), dark.rgba.end(), 0.0f);
    CHECK(fit_tone_curve(dark).exposure == ToneCurve{}.exposure);
}

TEST_CASE("pack and unpack are within 8-bit quantization", "[codec]") {
    const ToneCurve curve;
    const FloatImage lm = synthetic_lightmap(128);
    const ByteImage frame = pack_lightmap(lm, curve);
    REQUIRE(frame.width == 256);
    REQUIRE(frame.height == 128);
    // Layout: left = RGB, right = A as grey, each round(255 * curve).
    for (int y = 0; y < 128; y += 17) {
        for (int x = 0; x < 128; x += 13) {
            const float* t = lm.at(x, y);
            const std::uint8_t* l = &frame.rgba[(std::size_t(y) * 256 + x) * 4];
            const std::uint8_t* r = &frame.rgba[(std::size_t(y) * 256 + 128 + x) * 4];
            for (int c = 0; c < 3; ++c) CHECK(std::abs(int(l[c]) - int(std::lround(255.0f * curve.encode(t[c])))) <= 1);
            CHECK(r[0] == r[1]);
            CHECK(r[1] == r[2]);
            CHECK(std::abs(int(r[0]) - int(std::lround(255.0f * curve.encode(t[3])))) <= 1);
        }
    }
    const FloatImage back = unpack_lightmap(frame, curve);
    REQUIRE(back.width == 128);
    REQUIRE(back.height == 128);
    double worst = 0.0;
    for (std::size_t i = 0; i < lm.rgba.size(); ++i) {
        const double err = std::abs(double(curve.encode(back.rgba[i])) - double(curve.encode(lm.rgba[i])));
        worst = std::max(worst, err);
    }
    // Half a code value, plus float slack.
    CHECK(worst <= 0.5 / 255.0 + 1e-5);
    const double p = psnr_curve(lm, back, curve);
    std::printf("[codec] pack/unpack 128: worst curve error %.3f/255, PSNR %.2f dB\n", worst * 255.0, p);
    CHECK(p > 55.0);   // uniform quantization gives ~59 dB

    // Out-of-range texels: clamp, zero.
    FloatImage odd = lm;
    odd.at(0, 0)[0] = 65000.0f;
    odd.at(1, 0)[1] = std::numeric_limits<float>::quiet_NaN();
    odd.at(2, 0)[2] = -3.0f;
    const ByteImage f2 = pack_lightmap(odd, curve);
    CHECK(f2.rgba[0] == 255);
    CHECK(f2.rgba[4 + 1] == 0);
    CHECK(f2.rgba[8 + 2] == 0);

    FloatImage bad;
    bad.width = 128;
    bad.height = 64;
    bad.rgba.resize(128 * 64 * 4);
    CHECK_THROWS_AS(pack_lightmap(bad, curve), std::runtime_error);
}

TEST_CASE("BT.709 full-range conversion round-trips", "[codec]") {
    ByteImage img;
    img.width = img.height = 16;
    img.rgba.resize(16 * 16 * 4);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            std::uint8_t* p = &img.rgba[(y * 16 + x) * 4];
            // Constant over each 2x2 block, so 4:2:0 loses nothing.
            p[0] = std::uint8_t((x / 2) * 36);
            p[1] = std::uint8_t((y / 2) * 36);
            p[2] = std::uint8_t(((x / 2 + y / 2) % 8) * 36);
            p[3] = 255;
        }
    const Yuv420 yuv = rgb_to_yuv420(img);
    const ByteImage back = yuv420_to_rgb(yuv.y.data(), 16, yuv.u.data(), 8, yuv.v.data(), 8, 16, 16);
    int worst = 0;
    for (std::size_t i = 0; i < img.rgba.size(); ++i) worst = std::max(worst, std::abs(int(img.rgba[i]) - int(back.rgba[i])));
    CHECK(worst <= 2);
    // Grey stays grey: chroma exactly neutral.
    ByteImage grey = img;
    for (std::size_t i = 0; i < grey.rgba.size(); i += 4) grey.rgba[i + 1] = grey.rgba[i + 2] = grey.rgba[i];
    const Yuv420 g = rgb_to_yuv420(grey);
    for (std::size_t i = 0; i < g.y.size(); ++i) CHECK(g.y[i] == grey.rgba[i * 4]);
    for (std::uint8_t c : g.u) CHECK(c == 128);
    for (std::uint8_t c : g.v) CHECK(c == 128);
}

TEST_CASE("encoded stream decodes to the lightmap within the PSNR target", "[codec]") {
    const int n = 128;
    const ToneCurve curve;
    LightmapEncoder enc(n, CodecOptions{}, curve);
    CHECK(enc.frame_width() == 2 * n);
    CHECK(enc.frame_height() == n);
    CHECK(enc.codec_string() == "avc1.64001F");   // High 3.1 at this size
    const std::string hello = enc.hello_json();
    CHECK(hello.find("\"codec\":\"avc1.64001F\"") != std::string::npos);
    CHECK(hello.find("\"toneCurve\":{\"type\":\"log1p\",\"exposure\":1,\"white\":64}") != std::string::npos);
    CHECK(hello.find("\"frameLayout\":\"rgb_left_alpha_right\"") != std::string::npos);
    CHECK(ToneCurve{2.5f, 100.0f}.json() == "{\"type\":\"log1p\",\"exposure\":2.5,\"white\":100}");
    CHECK(hello.find("\"transfer\":\"iec61966-2-1\"") != std::string::npos);

    Decoder dec;
    const int frames = 6;
    double worst_rgb = 1e9, worst_curve = 1e9;
    std::size_t total_bytes = 0, key_bytes = 0;
    for (int i = 0; i < frames; ++i) {
        const FloatImage lm = synthetic_lightmap(n, 0.15f * float(i));
        bool key = false;
        const std::vector<std::uint8_t> au = enc.encode(lm, false, &key);
        REQUIRE(!au.empty());
        CHECK(key == (i == 0));
        total_bytes += au.size();
        if (i == 0) key_bytes = au.size();

        ByteImage decoded;
        REQUIRE(dec.decode(au, decoded));   // zero latency: out right away
        CHECK(dec.last_key == (i == 0));
        CHECK(dec.range == AVCOL_RANGE_JPEG);
        CHECK(dec.matrix == AVCOL_SPC_BT709);
        CHECK(dec.primaries == AVCOL_PRI_BT709);
        CHECK(dec.transfer == AVCOL_TRC_IEC61966_2_1);

        const ByteImage packed = pack_lightmap(lm, curve);
        const double p_rgb = psnr_rgb8(packed, decoded);
        const FloatImage recovered = unpack_lightmap(decoded, curve);
        const double p_curve = psnr_curve(lm, recovered, curve);
        std::printf("[codec] %dx%d frame %d (%s): %zu bytes, PSNR 8-bit frame %.2f dB, lightmap (curve space) %.2f dB\n",
                    n, n, i, key ? "IDR" : "P", au.size(), p_rgb, p_curve);
        worst_rgb = std::min(worst_rgb, p_rgb);
        worst_curve = std::min(worst_curve, p_curve);
    }
    std::printf("[codec] default settings (crf %.0f): key frame %zu bytes, mean %.0f bytes/frame, worst PSNR %.2f dB "
                "(frame) / %.2f dB (curve space)\n",
                double(CodecOptions{}.crf), key_bytes, double(total_bytes) / frames, worst_rgb, worst_curve);
    CHECK(worst_rgb >= 40.0);
    CHECK(worst_curve >= 40.0);
}

TEST_CASE("the steady quantizer: re-sending a lightmap after a large change costs next to nothing", "[codec]") {
    // A light change (the spot moves, the gradients shift), then the same
    // lightmap again and again, as a server sends while only a few texels
    // change. x264's defaults quantize the large change coarsely and spend
    // every later frame refining it; the steady quantizer does not.
    const int n = 128;
    const ToneCurve curve;
    const FloatImage before = synthetic_lightmap(n, 0.0f), after = synthetic_lightmap(n, 2.0f);
    const ByteImage target = pack_lightmap(after, curve);
    std::size_t repeat_bytes[2] = {0, 0};
    double psnr_after_change[2] = {0, 0};
    for (bool steady : {true, false}) {
        CAPTURE(steady);
        CodecOptions options;
        options.steady_quantizer = steady;
        LightmapEncoder enc(n, options, curve);
        Decoder dec;
        ByteImage decoded;
        REQUIRE(dec.decode(enc.encode(before, true), decoded));
        const auto change = enc.encode(after, false);
        REQUIRE(dec.decode(change, decoded));
        const double psnr_change = psnr_rgb8(target, decoded);
        std::size_t repeats = 0;
        for (int i = 0; i < 4; ++i) {
            const auto au = enc.encode(after, false);
            repeats += au.size();
            REQUIRE(dec.decode(au, decoded));
        }
        std::printf("[codec] %s quantizer: the change %zu bytes (PSNR %.2f dB), then 4 unchanged frames %zu bytes "
                    "(PSNR %.2f dB)\n",
                    steady ? "steady" : "adaptive", change.size(), psnr_change, repeats, psnr_rgb8(target, decoded));
        repeat_bytes[steady ? 0 : 1] = repeats;
        psnr_after_change[steady ? 0 : 1] = psnr_change;
        CHECK(psnr_change >= 40.0);
    }
    CHECK(repeat_bytes[0] * 4 < repeat_bytes[1]);
    // What the steady quantizer does not re-send it sent with the change.
    CHECK(psnr_after_change[0] > psnr_after_change[1]);
}

TEST_CASE("the gradient half's quantizer offset codes u coarser and leaves RGB as it was", "[codec]") {
    // directional_l1 with --direction-qp: the right half's macroblocks get a
    // coarser quantizer, the RGB half keeps its own.
    const int n = 128;
    const ToneCurve curve;
    const FloatImage lm = synthetic_lightmap(n);
    FloatImage direction;
    direction.width = direction.height = n;
    direction.rgba.resize(std::size_t(n) * n * 4);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const float u = (x + 0.5f) / n, v = (y + 0.5f) / n;
            float* d = direction.at(x, y);
            // Smooth, with texel-scale ripple like the cones' noise.
            d[0] = 1.5f * std::sin(5.0f * u) + 0.3f * std::sin(1.7f * float(x * y % 13));
            d[1] = -1.0f + 2.0f * v + 0.3f * std::cos(2.3f * float((x + 3 * y) % 11));
            d[2] = 0.8f * u * v - 0.4f;
        }
    const ByteImage target = pack_lightmap(lm, curve, &direction);
    const auto half = [&](const ByteImage& img, bool right) {
        ByteImage h;
        h.width = n;
        h.height = n;
        h.rgba.resize(std::size_t(n) * n * 4);
        for (int y = 0; y < n; ++y)
            std::memcpy(&h.rgba[std::size_t(y) * n * 4], &img.rgba[(std::size_t(y) * img.width + (right ? n : 0)) * 4],
                        std::size_t(n) * 4);
        return h;
    };
    std::size_t bytes[2];
    double psnr_rgb[2], psnr_u[2];
    for (int i = 0; i < 2; ++i) {
        CodecOptions options;
        options.direction_qp_offset = i == 0 ? 0.0f : 12.0f;
        LightmapEncoder enc(n, options, curve, FrameLayout::DirectionalL1);
        const auto au = enc.encode(lm, &direction, true);
        Decoder dec;
        ByteImage decoded;
        REQUIRE(dec.decode(au, decoded));
        bytes[i] = au.size();
        psnr_rgb[i] = psnr_rgb8(half(target, false), half(decoded, false));
        psnr_u[i] = psnr_rgb8(half(target, true), half(decoded, true));
        std::printf("[codec] directional key frame, gradient quantizer +%.0f: %zu bytes, PSNR RGB half %.2f dB, "
                    "gradient half %.2f dB\n", double(options.direction_qp_offset), bytes[i], psnr_rgb[i], psnr_u[i]);
    }
    // The bounds tell an applied offset from an ignored one, which gives the
    // same bytes and PSNR to the byte (x264 ignores offsets with AQ off).
    CHECK(bytes[1] < bytes[0] * 3 / 4);
    CHECK(psnr_u[1] < psnr_u[0] - 0.5);
    CHECK(std::abs(psnr_rgb[1] - psnr_rgb[0]) < 0.5);

    // The view layout has no gradient half: the offset changes nothing.
    CodecOptions offset;
    offset.direction_qp_offset = 12.0f;
    LightmapEncoder plain(n, {}, curve), with_offset(n, offset, curve);
    CHECK(plain.encode(lm, true) == with_offset.encode(lm, true));
    offset.direction_qp_offset = 60.0f;
    CHECK_THROWS_WITH(LightmapEncoder(n, offset, curve, FrameLayout::DirectionalL1), Catch::Contains("-51..51"));
}

TEST_CASE("a charted lightmap with hard borders", "[codec]") {
    // Closer to a baked atlas: rectangular charts of different colours on a
    // black background, smooth inside, hard edges (where 4:2:0 chroma hurts).
    const int n = 256;
    const ToneCurve curve;
    FloatImage lm = synthetic_lightmap(n);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const int cx = x / 37, cy = y / 29;
            const bool gutter = x % 37 < 3 || y % 29 < 3;
            float* p = lm.at(x, y);
            const float tint[3] = {float((cx * 3 + cy) % 5) / 4.0f, float((cx + cy * 2) % 3) / 2.0f, float((cx * cy) % 4) / 3.0f};
            for (int c = 0; c < 4; ++c) p[c] = gutter ? 0.0f : p[c] * (c < 3 ? 0.2f + tint[c] : 1.0f);
        }
    LightmapEncoder enc(n, CodecOptions{}, curve);
    Decoder dec;
    const auto au = enc.encode(lm, true);
    ByteImage decoded;
    REQUIRE(dec.decode(au, decoded));
    const ByteImage packed = pack_lightmap(lm, curve);
    // The same frame through 4:2:0 alone (no H.264), to separate the losses.
    const Yuv420 yuv = rgb_to_yuv420(packed);
    const ByteImage chroma_only = yuv420_to_rgb(yuv.y.data(), packed.width, yuv.u.data(), packed.width / 2, yuv.v.data(),
                                                packed.width / 2, packed.width, packed.height);
    const double p_codec = psnr_rgb8(packed, decoded), p_420 = psnr_rgb8(packed, chroma_only);
    std::printf("[codec] charted %dx%d key frame: %zu bytes, PSNR 8-bit frame %.2f dB (4:2:0 alone %.2f dB), "
                "lightmap (curve space) %.2f dB\n",
                n, n, au.size(), p_codec, p_420, psnr_curve(lm, unpack_lightmap(decoded, curve), curve));
    CHECK(p_codec >= 30.0);
}

TEST_CASE("bitrate mode stays near its budget", "[codec]") {
    const int n = 128, fps = 30;
    CodecOptions opt;
    opt.bitrate_kbps = 1500;
    opt.fps = fps;
    const ToneCurve curve;
    LightmapEncoder enc(n, opt, curve);
    Decoder dec;
    std::size_t total = 0;
    double worst = 1e9;
    const int frames = 8;
    for (int i = 0; i < frames; ++i) {
        const FloatImage lm = synthetic_lightmap(n, 0.1f * float(i));
        const auto au = enc.encode(lm, false);
        total += au.size();
        ByteImage decoded;
        REQUIRE(dec.decode(au, decoded));
        worst = std::min(worst, psnr_rgb8(pack_lightmap(lm, curve), decoded));
    }
    const double kbps = double(total) * 8.0 * fps / frames / 1000.0;
    std::printf("[codec] %d kbps target: %.0f kbps over %d frames, %.0f bytes/frame, worst PSNR %.2f dB\n",
                opt.bitrate_kbps, kbps, frames, double(total) / frames, worst);
    CHECK(kbps < 2.0 * opt.bitrate_kbps);
    CHECK(worst >= 30.0);
}

TEST_CASE("key frames carry SPS and PPS; P frames carry no IDR", "[codec]") {
    LightmapEncoder enc(64);
    CHECK(enc.codec_string() == "avc1.64001F");
    for (int i = 0; i < 7; ++i) {
        const bool force = i == 4;
        bool key = false;
        const auto au = enc.encode(synthetic_lightmap(64, 0.2f * float(i)), force, &key);
        const std::vector<int> t = nal_types(au);
        INFO("frame " << i << " NAL types " << Catch::Detail::stringify(t));
        if (i == 0 || i == 4) {
            CHECK(key);
            REQUIRE(has(t, 7));
            REQUIRE(has(t, 8));
            REQUIRE(has(t, 5));
            CHECK(index_of(t, 7) < index_of(t, 8));
            CHECK(index_of(t, 8) < index_of(t, 5));
            CHECK(!has(t, 1));
        } else {
            CHECK(!key);
            CHECK(!has(t, 5));
            CHECK(!has(t, 7));
            CHECK(!has(t, 8));
            CHECK(has(t, 1));
        }
    }
    CHECK(enc.frames_encoded() == 7);
}

TEST_CASE("a client joining mid-stream decodes from the forced key frame", "[codec]") {
    const ToneCurve curve;
    LightmapEncoder enc(64);
    for (int i = 0; i < 3; ++i) enc.encode(synthetic_lightmap(64, 0.3f * float(i)), false);
    const FloatImage lm = synthetic_lightmap(64, 1.5f);
    Decoder late;   // a fresh decoder: it has seen nothing before
    ByteImage decoded;
    REQUIRE(late.decode(enc.encode(lm, true), decoded));
    CHECK(late.last_key);
    CHECK(psnr_rgb8(pack_lightmap(lm, curve), decoded) >= 40.0);
    const FloatImage next = synthetic_lightmap(64, 1.8f);
    REQUIRE(late.decode(enc.encode(next, false), decoded));
    CHECK(psnr_rgb8(pack_lightmap(next, curve), decoded) >= 40.0);
}

TEST_CASE("output order equals input order", "[codec]") {
    const int n = 64, frames = 5;
    const ToneCurve curve;
    LightmapEncoder enc(n);
    Decoder dec;
    std::vector<ByteImage> inputs, outputs;
    for (int i = 0; i < frames; ++i) {
        // Clearly different frames: a spot that jumps across the map.
        const FloatImage lm = synthetic_lightmap(n, 1.0f * float(i));
        inputs.push_back(pack_lightmap(lm, curve));
        const auto au = enc.encode(lm, false);
        REQUIRE(!au.empty());   // each call returns its own frame
        ByteImage decoded;
        REQUIRE(dec.decode(au, decoded));
        outputs.push_back(decoded);
    }
    for (int i = 0; i < frames; ++i) {
        int best = -1;
        double best_psnr = -1.0;
        for (int j = 0; j < frames; ++j) {
            const double p = psnr_rgb8(inputs[j], outputs[i]);
            if (p > best_psnr) best_psnr = p, best = j;
        }
        CHECK(best == i);
    }
}

TEST_CASE("encoder is deterministic", "[codec]") {
    auto run = [] {
        LightmapEncoder enc(64);
        std::vector<std::uint8_t> all;
        for (int i = 0; i < 3; ++i) {
            const auto au = enc.encode(synthetic_lightmap(64, 0.4f * float(i)), false);
            all.insert(all.end(), au.begin(), au.end());
        }
        return all;
    };
    CHECK(run() == run());
}

TEST_CASE("codec levels and errors", "[codec]") {
    CHECK(h264_level_for(128, 64, 30) == 31);
    CHECK(h264_level_for(1024, 512, 30) == 31);
    CHECK(h264_level_for(2048, 1024, 30) == 40);
    CHECK(h264_level_for(2048, 1024, 60) == 42);
    CHECK(h264_level_for(4096, 2048, 30) == 51);
    CHECK_THROWS_AS(h264_level_for(4096, 2048, 120), std::runtime_error);
    CHECK(LightmapEncoder(1024).codec_string() == "avc1.640028");   // 2048x1024: High 4.0
    CHECK(LightmapEncoder(2048).codec_string() == "avc1.640033");   // 4096x2048: High 5.1
    CHECK_THROWS_AS(LightmapEncoder(63), std::runtime_error);
    CHECK_THROWS_AS(LightmapEncoder(8), std::runtime_error);
    CodecOptions bad;
    bad.preset = "warp-speed";
    CHECK_THROWS_WITH(LightmapEncoder(64, bad), Catch::Contains("unknown x264 preset"));
    LightmapEncoder enc(64);
    CHECK_THROWS_AS(enc.encode(synthetic_lightmap(128), false), std::runtime_error);
}
