#include "streaming/lightmap_codec.h"

#include "engine/fault_injection.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>

extern "C" {
#include <x264.h>
}

namespace lc {

// ---------------------------------------------------------------- tone curve

void ToneCurve::validate() const {
    if (!(std::isfinite(exposure) && exposure > 0.0f) || !(std::isfinite(white) && white > 0.0f))
        throw std::runtime_error("lightmap codec: tone curve needs finite exposure > 0 and white > 0 (got exposure " +
                                 std::to_string(exposure) + ", white " + std::to_string(white) + ")");
}

float ToneCurve::encode(float linear) const {
    if (!(linear > 0.0f)) return 0.0f;   // NaN, negatives, -inf, 0
    if (linear >= white) return 1.0f;    // includes +inf
    const double v = std::log1p(double(exposure) * linear) / std::log1p(double(exposure) * white);
    return static_cast<float>(std::clamp(v, 0.0, 1.0));
}

ToneCurve fit_tone_curve(const FloatImage& lightmap, float headroom) {
    std::vector<float> values;
    values.reserve(lightmap.rgba.size());
    for (float v : lightmap.rgba)
        if (v > 0.0f && std::isfinite(v)) values.push_back(v);
    ToneCurve curve;
    if (values.size() < 16) return curve;
    auto at = [&](double q) {
        const std::size_t i = std::min(values.size() - 1, static_cast<std::size_t>(q * (values.size() - 1)));
        std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(i), values.end());
        return values[i];
    };
    const float median = at(0.5), high = at(0.999);
    curve.exposure = 10.0f / std::max(median, 1e-6f);
    curve.white = std::max(headroom * high, 4.0f * median);
    curve.validate();
    return curve;
}

float ToneCurve::decode(float v) const {
    if (!(v > 0.0f)) return 0.0f;
    if (v >= 1.0f) return white;
    return static_cast<float>(std::expm1(double(v) * std::log1p(double(exposure) * white)) / exposure);
}

std::string ToneCurve::json() const {
    char buf[128];
    std::snprintf(buf, sizeof buf, "{\"type\":\"log1p\",\"exposure\":%.9g,\"white\":%.9g}", double(exposure),
                  double(white));
    return buf;
}

// ---------------------------------------------------------------- frame layout

namespace {

void check_size(int n, const char* what) {
    if (n < 16 || n > 4096 || n % 2 != 0)
        throw std::runtime_error(std::string("lightmap codec: ") + what + " " + std::to_string(n) +
                                 " must be even and in 16..4096");
}

int checked_lightmap_size(int n, const ToneCurve& curve) {
    curve.validate();
    check_lightmap_size(n);
    return n;
}

// BT.709, as the shaders' lc_luminance: directional_l1's A.
float luminance(float r, float g, float b) { return 0.2126f * r + 0.7152f * g + 0.0722f * b; }

std::uint8_t clamp_byte(double v) {
    return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

}  // namespace

void check_lightmap_size(int n) { check_size(n, "lightmap size"); }

const char* to_string(FrameLayout layout) {
    return layout == FrameLayout::DirectionalL1 ? "directional_l1" : "rgb_left_alpha_right";
}

std::uint8_t direction_code(float u) {
    if (!(u == u)) return kDirectionZeroCode;   // NaN: no gradient
    const float c = kDirectionZeroCode + std::round(u / kDirectionRange * 127.0f);
    return static_cast<std::uint8_t>(std::clamp(c, 1.0f, 255.0f));
}

float direction_value(std::uint8_t code) { return (float(code) - kDirectionZeroCode) * kDirectionRange / 127.0f; }

std::array<float, 255> tone_code_midpoints(const ToneCurve& curve) {
    std::array<float, 255> mid;
    for (int c = 0; c < 255; ++c) mid[c] = curve.decode((c + 0.5f) / 255.0f);
    return mid;
}

ByteImage pack_lightmap(const FloatImage& lightmap, const ToneCurve& curve, const FloatImage* direction) {
    curve.validate();
    if (lightmap.width != lightmap.height)
        throw std::runtime_error("lightmap codec: lightmap must be square, got " + std::to_string(lightmap.width) + "x" +
                                 std::to_string(lightmap.height));
    check_size(lightmap.width, "lightmap size");
    const int n = lightmap.width;
    if (lightmap.rgba.size() != std::size_t(n) * n * 4)
        throw std::runtime_error("lightmap codec: lightmap has " + std::to_string(lightmap.rgba.size()) +
                                 " floats, expected " + std::to_string(std::size_t(n) * n * 4));
    if (direction && (direction->width != n || direction->height != n || direction->rgba.size() != lightmap.rgba.size()))
        throw std::runtime_error("lightmap codec: the direction image must be " + std::to_string(n) + "x" +
                                 std::to_string(n) + " RGBA like the lightmap, got " + std::to_string(direction->width) +
                                 "x" + std::to_string(direction->height));
    // The curve is monotonic, so a binary search over the midpoints finds
    // each code without a log per channel, identically across calls.
    const std::array<float, 255> mid = tone_code_midpoints(curve);
    auto code = [&](float x) -> std::uint8_t {
        if (!(x > 0.0f)) return 0;   // NaN / negative
        return static_cast<std::uint8_t>(std::upper_bound(mid.begin(), mid.end(), x) - mid.begin());
    };
    ByteImage frame;
    frame.width = 2 * n;
    frame.height = n;
    frame.rgba.resize(std::size_t(frame.width) * frame.height * 4);
    for (int y = 0; y < n; ++y) {
        std::uint8_t* row = &frame.rgba[std::size_t(y) * frame.width * 4];
        for (int x = 0; x < n; ++x) {
            const float* t = lightmap.at(x, y);
            std::uint8_t* l = row + std::size_t(x) * 4;
            std::uint8_t* r = row + std::size_t(n + x) * 4;
            l[0] = code(t[0]);
            l[1] = code(t[1]);
            l[2] = code(t[2]);
            l[3] = 255;
            if (direction) {
                // directional_l1: the gradient u in place of A (the clients
                // take the luminance of RGB instead).
                const float* u = direction->at(x, y);
                for (int c = 0; c < 3; ++c) r[c] = direction_code(u[c]);
            } else {
                r[0] = r[1] = r[2] = code(t[3]);
            }
            r[3] = 255;
        }
    }
    return frame;
}

FloatImage unpack_lightmap(const std::uint8_t* rgba, int frame_width, int frame_height, const ToneCurve& curve,
                           FloatImage* direction) {
    curve.validate();
    if (frame_width != 2 * frame_height || frame_width % 2 != 0)
        throw std::runtime_error("lightmap codec: frame " + std::to_string(frame_width) + "x" +
                                 std::to_string(frame_height) + " is not 2N x N");
    const int n = frame_width / 2;
    check_size(n, "frame height");
    float lut[256];
    for (int c = 0; c < 256; ++c) lut[c] = curve.decode(c / 255.0f);
    FloatImage out;
    out.width = out.height = n;
    out.rgba.resize(std::size_t(n) * n * 4);
    if (direction) {
        direction->width = direction->height = n;
        direction->rgba.assign(std::size_t(n) * n * 4, 0.0f);
    }
    for (int y = 0; y < n; ++y) {
        const std::uint8_t* row = rgba + std::size_t(y) * frame_width * 4;
        for (int x = 0; x < n; ++x) {
            const std::uint8_t* l = row + std::size_t(x) * 4;
            const std::uint8_t* r = row + std::size_t(n + x) * 4;
            float* t = out.at(x, y);
            t[0] = lut[l[0]];
            t[1] = lut[l[1]];
            t[2] = lut[l[2]];
            if (direction) {
                t[3] = luminance(t[0], t[1], t[2]);
                float* u = direction->at(x, y);
                for (int c = 0; c < 3; ++c) u[c] = direction_value(r[c]);
                u[3] = 1.0f;
            } else {
                t[3] = lut[r[1]];
            }
        }
    }
    return out;
}

// ---------------------------------------------------------------- colour

namespace {
constexpr double kKr = 0.2126, kKb = 0.0722, kKg = 1.0 - kKr - kKb;
constexpr double kCbScale = 2.0 * (1.0 - kKb);   // 1.8556
constexpr double kCrScale = 2.0 * (1.0 - kKr);   // 1.5748
}  // namespace

Yuv420 rgb_to_yuv420(const ByteImage& rgb) {
    if (rgb.width <= 0 || rgb.height <= 0 || rgb.width % 2 || rgb.height % 2)
        throw std::runtime_error("lightmap codec: YUV 4:2:0 needs even frame dimensions, got " +
                                 std::to_string(rgb.width) + "x" + std::to_string(rgb.height));
    const int w = rgb.width, h = rgb.height, cw = w / 2, ch = h / 2;
    Yuv420 out;
    out.width = w;
    out.height = h;
    out.y.resize(std::size_t(w) * h);
    out.u.resize(std::size_t(cw) * ch);
    out.v.resize(std::size_t(cw) * ch);
    for (int cy = 0; cy < ch; ++cy) {
        for (int cx = 0; cx < cw; ++cx) {
            double cb = 0.0, cr = 0.0;
            for (int dy = 0; dy < 2; ++dy) {
                for (int dx = 0; dx < 2; ++dx) {
                    const int x = 2 * cx + dx, y = 2 * cy + dy;
                    const std::uint8_t* p = &rgb.rgba[(std::size_t(y) * w + x) * 4];
                    const double r = p[0], g = p[1], b = p[2];
                    const double yy = kKr * r + kKg * g + kKb * b;
                    out.y[std::size_t(y) * w + x] = clamp_byte(yy);
                    cb += (b - yy) / kCbScale;
                    cr += (r - yy) / kCrScale;
                }
            }
            out.u[std::size_t(cy) * cw + cx] = clamp_byte(128.0 + cb / 4.0);
            out.v[std::size_t(cy) * cw + cx] = clamp_byte(128.0 + cr / 4.0);
        }
    }
    return out;
}

ByteImage yuv420_to_rgb(const std::uint8_t* y, int y_stride, const std::uint8_t* u, int u_stride,
                        const std::uint8_t* v, int v_stride, int width, int height) {
    ByteImage out;
    out.width = width;
    out.height = height;
    out.rgba.resize(std::size_t(width) * height * 4);
    for (int j = 0; j < height; ++j) {
        for (int i = 0; i < width; ++i) {
            const double yy = y[std::size_t(j) * y_stride + i];
            const double cb = u[std::size_t(j / 2) * u_stride + i / 2] - 128.0;
            const double cr = v[std::size_t(j / 2) * v_stride + i / 2] - 128.0;
            const double r = yy + kCrScale * cr;
            const double b = yy + kCbScale * cb;
            const double g = (yy - kKr * r - kKb * b) / kKg;
            std::uint8_t* p = &out.rgba[(std::size_t(j) * width + i) * 4];
            p[0] = clamp_byte(r);
            p[1] = clamp_byte(g);
            p[2] = clamp_byte(b);
            p[3] = 255;
        }
    }
    return out;
}

// ---------------------------------------------------------------- level

int h264_level_for(int width, int height, int fps) {
    struct Level { int idc; long max_mbps, max_fs; };
    static constexpr Level kLevels[] = {
        {31, 108000, 3600}, {32, 216000, 5120},  {40, 245760, 8192},   {41, 245760, 8192},
        {42, 522240, 8704}, {50, 589824, 22080}, {51, 983040, 36864}, {52, 2073600, 36864},
    };
    const long mbw = (width + 15) / 16, mbh = (height + 15) / 16, fs = mbw * mbh;
    for (const Level& l : kLevels) {
        const double max_dim = std::sqrt(8.0 * l.max_fs);
        if (fs <= l.max_fs && fs * fps <= l.max_mbps && mbw <= max_dim && mbh <= max_dim) return l.idc;
    }
    throw std::runtime_error("lightmap codec: no H.264 level up to 5.2 holds " + std::to_string(width) + "x" +
                             std::to_string(height) + " at " + std::to_string(fps) + " fps");
}

// ---------------------------------------------------------------- encoder

namespace {

// x264 reports problems through its log callback only; keep the last error
// so the exception can say what x264 said.
void x264_log(void* priv, int level, const char* fmt, va_list args) {
    if (level > X264_LOG_WARNING) return;
    char buf[512];
    std::vsnprintf(buf, sizeof buf, fmt, args);
    std::string line(buf);
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    auto* last = static_cast<std::string*>(priv);
    if (level == X264_LOG_ERROR) *last = line;
    else std::fprintf(stderr, "x264 [warning]: %s\n", line.c_str());
}

void append_nals(std::vector<std::uint8_t>& out, x264_nal_t* nals, int count) {
    for (int i = 0; i < count; ++i) out.insert(out.end(), nals[i].p_payload, nals[i].p_payload + nals[i].i_payload);
}

}  // namespace

struct FrameEncoder::Impl {
    x264_t* enc = nullptr;
    x264_picture_t pic{};
    std::string last_error;
    int keyint = 0;
    std::vector<float> qp_offsets;   // per macroblock, raster order; empty: none
    ~Impl() {
        if (enc) x264_encoder_close(enc);
    }
    std::string why(const std::string& what) const {
        return "lightmap codec: " + what + (last_error.empty() ? std::string() : ": x264 says \"" + last_error + "\"");
    }
};

FrameEncoder::FrameEncoder(int width, int height, const CodecOptions& options, RightPartQp right_part)
    : impl_(std::make_unique<Impl>()), width_(width), height_(height) {
    if (width < 16 || height < 16 || width % 2 || height % 2 || width > 8192 || height > 8192)
        throw std::runtime_error("lightmap codec: frame " + std::to_string(width) + "x" + std::to_string(height) +
                                 " must have even sides in 16..8192");
    if (options.fps <= 0 || options.fps > 240)
        throw std::runtime_error("lightmap codec: fps " + std::to_string(options.fps) + " must be in 1..240");
    if (options.bitrate_kbps < 0) throw std::runtime_error("lightmap codec: bitrate_kbps must be >= 0");
    if (options.bitrate_kbps == 0 && !(options.crf >= 0.0f && options.crf <= 51.0f))
        throw std::runtime_error("lightmap codec: crf " + std::to_string(options.crf) + " must be in 0..51");
    if (!(right_part.qp_offset >= -51.0f && right_part.qp_offset <= 51.0f))
        throw std::runtime_error("lightmap codec: quantizer offset " + std::to_string(right_part.qp_offset) +
                                 " must be in -51..51");

    x264_param_t p;
    const char* preset = options.preset ? options.preset : "veryfast";
    if (x264_param_default_preset(&p, preset, "zerolatency") < 0)
        throw std::runtime_error(std::string("lightmap codec: unknown x264 preset '") + preset + "'");
    p.pf_log = x264_log;
    p.p_log_private = &impl_->last_error;
    p.i_log_level = X264_LOG_WARNING;

    p.i_width = width_;
    p.i_height = height_;
    p.i_csp = X264_CSP_I420;
    p.i_fps_num = static_cast<std::uint32_t>(options.fps);
    p.i_fps_den = 1;
    p.i_timebase_num = 1;
    p.i_timebase_den = static_cast<std::uint32_t>(options.fps);
    p.b_vfr_input = 0;

    // Low latency and determinism: one thread, no B-frames, no lookahead,
    // frame types only from the caller (no scene cuts).
    p.i_threads = 1;
    p.i_lookahead_threads = 1;
    p.b_sliced_threads = 0;
    p.b_deterministic = 1;
    p.i_bframe = 0;
    p.rc.i_lookahead = 0;
    p.i_sync_lookahead = 0;
    p.i_scenecut_threshold = 0;
    p.b_intra_refresh = 0;
    p.i_keyint_max = options.keyint > 0 ? options.keyint : X264_KEYINT_MAX_INFINITE;
    p.i_keyint_min = 1;
    // The lightmap is data, not a picture to look at: no psy tricks that
    // trade PSNR for perceived detail.
    p.analyse.b_psy = 0;
    p.analyse.b_transform_8x8 = 1;   // High profile (what the codec string says)

    // Stream layout: Annex-B start codes, SPS/PPS in front of every IDR.
    p.b_annexb = 1;
    p.b_repeat_headers = 1;
    p.b_aud = 0;

    // VUI: exactly the conversion rgb_to_yuv420 does.
    p.vui.i_colmatrix = ColourTags::matrix;
    p.vui.i_colorprim = ColourTags::primaries;
    p.vui.i_transfer = ColourTags::transfer;
    p.vui.b_fullrange = ColourTags::full_range ? 1 : 0;
    p.vui.i_chroma_loc = 1;   // centre: 2x2 box average

    p.i_level_idc = h264_level_for(p.i_width, p.i_height, options.fps);
    if (options.bitrate_kbps > 0) {
        p.rc.i_rc_method = X264_RC_ABR;
        p.rc.i_bitrate = options.bitrate_kbps;
        p.rc.i_vbv_max_bitrate = options.bitrate_kbps;
        // About one frame of buffer: a frame leaves within a frame interval.
        p.rc.i_vbv_buffer_size = std::max(1, options.bitrate_kbps / options.fps);
    } else {
        p.rc.i_rc_method = X264_RC_CRF;
        p.rc.f_rf_constant = options.crf;
        if (options.steady_quantizer) {
            p.rc.f_qcompress = 1.0f;
            p.rc.i_aq_mode = X264_AQ_NONE;
        }
    }
    if (right_part.qp_offset != 0.0f) {
        const int mb_w = (width_ + 15) / 16, mb_h = (height_ + 15) / 16;
        impl_->qp_offsets.assign(std::size_t(mb_w) * mb_h, 0.0f);
        for (int y = 0; y < mb_h; ++y)
            for (int x = 0; x < mb_w; ++x)
                if (16 * x >= right_part.from_x) impl_->qp_offsets[std::size_t(y) * mb_w + x] = right_part.qp_offset;
        // x264 takes per-macroblock offsets only with AQ on, and turns AQ off
        // at strength 0: at 0.001 its own offsets stay under 0.02 QP, so the
        // steady quantizer stays steady.
        if (p.rc.i_aq_mode == X264_AQ_NONE) {
            p.rc.i_aq_mode = X264_AQ_VARIANCE;
            p.rc.f_aq_strength = 0.001f;
        }
    }
    if (x264_param_apply_profile(&p, "high") < 0) throw std::runtime_error(impl_->why("x264 rejected profile high"));

    impl_->keyint = options.keyint;
    impl_->enc = x264_encoder_open(&p);
    if (!impl_->enc)
        throw std::runtime_error(impl_->why("x264_encoder_open failed for " + std::to_string(p.i_width) + "x" +
                                            std::to_string(p.i_height)));

    // The codec string from the SPS x264 will actually write.
    x264_nal_t* nals = nullptr;
    int count = 0;
    if (x264_encoder_headers(impl_->enc, &nals, &count) < 0) throw std::runtime_error(impl_->why("x264_encoder_headers failed"));
    for (int i = 0; i < count; ++i) {
        if (nals[i].i_type != NAL_SPS) continue;
        // Payload: start code (4 bytes in Annex-B), NAL header, profile_idc,
        // constraint flags, level_idc.
        const std::uint8_t* b = nals[i].p_payload;
        int off = 0;
        while (off + 3 < nals[i].i_payload && !(b[off] == 0 && b[off + 1] == 0 && b[off + 2] == 1)) ++off;
        off += 3;
        if (off + 4 > nals[i].i_payload) break;
        char s[16];
        std::snprintf(s, sizeof s, "avc1.%02X%02X%02X", b[off + 1], b[off + 2], b[off + 3]);
        codec_string_ = s;
    }
    if (codec_string_.empty()) throw std::runtime_error("lightmap codec: x264 wrote no SPS");

    if (x264_picture_alloc(&impl_->pic, X264_CSP_I420, p.i_width, p.i_height) < 0)
        throw std::runtime_error("lightmap codec: x264_picture_alloc failed");
}

FrameEncoder::~FrameEncoder() {
    if (impl_ && impl_->pic.img.plane[0]) x264_picture_clean(&impl_->pic);
}

LightmapEncoder::LightmapEncoder(int lightmap_size, const CodecOptions& options, const ToneCurve& curve, FrameLayout layout)
    : size_(checked_lightmap_size(lightmap_size, curve)),
      curve_(curve),
      layout_(layout),
      encoder_(2 * lightmap_size, lightmap_size, options,
               {lightmap_size, layout == FrameLayout::DirectionalL1 ? options.direction_qp_offset : 0.0f}) {}

LightmapEncoder::~LightmapEncoder() = default;

std::vector<std::uint8_t> LightmapEncoder::encode(const FloatImage& lightmap, bool force_key, bool* is_key) {
    return encode(lightmap, nullptr, force_key, is_key);
}

std::vector<std::uint8_t> LightmapEncoder::encode(const FloatImage& lightmap, const FloatImage* direction, bool force_key,
                                                  bool* is_key) {
    if (lightmap.width != size_ || lightmap.height != size_)
        throw std::runtime_error("lightmap codec: encoder is for " + std::to_string(size_) + "x" + std::to_string(size_) +
                                 ", got a " + std::to_string(lightmap.width) + "x" + std::to_string(lightmap.height) +
                                 " lightmap");
    if ((direction != nullptr) != (layout_ == FrameLayout::DirectionalL1))
        throw std::runtime_error(std::string("lightmap codec: the ") + to_string(layout_) + " layout " +
                                 (direction ? "has no direction image" : "needs the direction image"));
    return encode_packed(pack_lightmap(lightmap, curve_, direction), force_key, is_key);
}

std::vector<std::uint8_t> LightmapEncoder::encode_packed(const ByteImage& frame, bool force_key, bool* is_key) {
    return encoder_.encode(frame, force_key, is_key);
}

std::vector<std::uint8_t> FrameEncoder::encode(const ByteImage& frame, bool force_key, bool* is_key) {
    if (frame.width != width_ || frame.height != height_ ||
        frame.rgba.size() != std::size_t(frame.width) * frame.height * 4)
        throw std::runtime_error("lightmap codec: packed frame must be " + std::to_string(width_) + "x" +
                                 std::to_string(height_) + " RGBA, got " + std::to_string(frame.width) + "x" +
                                 std::to_string(frame.height));
    const Yuv420 yuv = rgb_to_yuv420(frame);
    x264_picture_t& pic = impl_->pic;
    const int w = frame.width, h = frame.height;
    for (int plane = 0; plane < 3; ++plane) {
        const std::vector<std::uint8_t>& src = plane == 0 ? yuv.y : plane == 1 ? yuv.u : yuv.v;
        const int pw = plane == 0 ? w : w / 2, ph = plane == 0 ? h : h / 2;
        for (int y = 0; y < ph; ++y)
            std::memcpy(pic.img.plane[plane] + std::size_t(y) * pic.img.i_stride[plane], &src[std::size_t(y) * pw], pw);
    }
    pic.i_type = (force_key || frames_ == 0) ? X264_TYPE_IDR : X264_TYPE_AUTO;
    pic.i_pts = frames_;
    pic.prop.quant_offsets = impl_->qp_offsets.empty() ? nullptr : impl_->qp_offsets.data();
    pic.prop.quant_offsets_free = nullptr;

    x264_nal_t* nals = nullptr;
    int count = 0;
    x264_picture_t out_pic;
    impl_->last_error.clear();
    const int bytes = fault_due("encoder") ? -1 : x264_encoder_encode(impl_->enc, &nals, &count, &pic, &out_pic);
    if (bytes < 0) throw std::runtime_error(impl_->why("x264_encoder_encode failed on frame " + std::to_string(frames_)));
    if (bytes == 0 || count == 0)
        throw std::runtime_error("lightmap codec: x264 delayed frame " + std::to_string(frames_) +
                                 " (zero-latency settings not in effect)");
    if (out_pic.i_pts != frames_)
        throw std::runtime_error("lightmap codec: x264 returned frame " + std::to_string(out_pic.i_pts) +
                                 " for input " + std::to_string(frames_));
    std::vector<std::uint8_t> au;
    au.reserve(static_cast<std::size_t>(bytes));
    append_nals(au, nals, count);
    if (is_key) *is_key = out_pic.b_keyframe != 0;
    ++frames_;
    return au;
}

std::string LightmapEncoder::hello_json() const {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "{\"codec\":\"%s\",\"codedWidth\":%d,\"codedHeight\":%d,\"lightmapSize\":%d,"
                  "\"frameLayout\":\"%s\",\"toneCurve\":%s,"
                  "\"colour\":{\"matrix\":\"bt709\",\"primaries\":\"bt709\",\"transfer\":\"iec61966-2-1\","
                  "\"fullRange\":%s}}",
                  codec_string().c_str(), frame_width(), frame_height(), size_, to_string(layout_), curve_.json().c_str(),
                  ColourTags::full_range ? "true" : "false");
    return buf;
}

}  // namespace lc
