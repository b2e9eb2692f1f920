// Lightmap video codec: an HDR RGBA lightmap as one H.264 stream (libx264)
// that a browser decodes with WebCodecs. See docs/codec.md.
//
//   1. Tone curve (ToneCurve): linear HDR -> [0,1], invertible, parameters
//      sent to the client in the stream's hello (LightmapEncoder::hello_json).
//   2. Frame layout (pack_lightmap): an N x N lightmap becomes a 2N x N 8-bit
//      RGB frame; left half = curve(RGB), right half = curve(A) as grey.
//   3. Colour conversion (rgb_to_yuv420): BT.709 matrix, full range, 4:2:0
//      with 2x2 box-averaged chroma. The VUI says the same (matrix BT.709,
//      primaries BT.709, transfer IEC 61966-2-1 (sRGB), full range).
//   4. LightmapEncoder: libx264, low latency (no B-frames, no lookahead, one
//      thread), SPS/PPS repeated at each IDR, Annex-B output, one access unit
//      out per frame in.
#pragma once

#include "engine/image_io.h"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace lc {

// v = log(1 + exposure*L) / log(1 + exposure*white), clamped to [0,1];
// inverse L = (exp(v * log(1 + exposure*white)) - 1) / exposure.
// NaN, negative and -inf map to 0; values above white (and +inf) to 1.
struct ToneCurve {
    float exposure = 1.0f;   // > 0; larger gives dark values more code values
    float white = 64.0f;     // > 0; linear value mapped to 1.0
    float encode(float linear) const;
    float decode(float v) const;   // v outside [0,1] is clamped first
    // {"type":"log1p","exposure":1,"white":64}: the hello's tone_curve object
    // (proto::Hello::tone_curve = nlohmann::json::parse(curve.json())).
    std::string json() const;
    // Throws std::runtime_error if exposure or white is not finite and > 0.
    void validate() const;
};

// A curve fitted to a lightmap's values: the knee 1/exposure sits at a tenth of
// the median non-zero channel value, so values from there up to `white` get
// about the same relative precision (ln(1 + exposure * white) / 255 per code,
// 2-3 % here); white is `headroom` times the 99.9th percentile (light edits
// may brighten the scene; brighter values clip). An all-dark lightmap keeps
// the defaults.
ToneCurve fit_tone_curve(const FloatImage& lightmap, float headroom = 8.0f);

// Throws std::runtime_error unless an N x N lightmap fits the frame layouts
// (N even, 16..4096).
void check_lightmap_size(int n);

// The 255 linear values halfway between decoded codes: code c + 1 starts at
// midpoints[c]. An 8-bit code is the number of midpoints <= x (x > 0; NaN
// and x <= 0 code as 0), exactly round(255 * encode(x)) up to the rounding of
// the midpoints. pack_lightmap and the GPU packer (streaming/gpu_frame_packer.h)
// both code with these, so their frames are byte-identical.
std::array<float, 255> tone_code_midpoints(const ToneCurve& curve);

// 8-bit planar YUV 4:2:0, full range; chroma planes are (width/2) x (height/2).
struct Yuv420 {
    int width = 0, height = 0;
    std::vector<std::uint8_t> y, u, v;
};

// How the lightmap fills the video frame (docs/codec.md):
//   RgbLeftAlphaRight ("rgb_left_alpha_right"): 2N x N, RGB | A;
//   DirectionalL1 ("directional_l1"): 2N x N, RGB | u, the gradient of
//     directional specular (gi/cone_tracer.h SpecularMode) in place of A,
//     which the clients take as the luminance of RGB.
enum class FrameLayout { RgbLeftAlphaRight, DirectionalL1 };
const char* to_string(FrameLayout layout);

// u per component in [-kDirectionRange, kDirectionRange] (the shaders'
// LC_DIRECTION_RANGE) as code 128 + round(127 u / range), clamped to 1..255:
// 128 is exactly 0. NaN codes as 0 (128).
constexpr float kDirectionRange = 4.0f;
constexpr int kDirectionZeroCode = 128;
std::uint8_t direction_code(float u);
float direction_value(std::uint8_t code);

// The frame for an N x N lightmap (N even, 16..4096): width 2N, height N.
// Texel (x, y) of the lightmap -> frame pixel (x, y) = curve(R, G, B) and
// frame pixel (N + x, y) = (curve(A), curve(A), curve(A)). Each channel is
// round(255 * curve(value)). The frame's alpha is 255. With `direction`
// (N x N, xyz = u) the layout is directional_l1: pixel (N + x, y) =
// direction_code(u.xyz) of texel (x, y) instead (A is not sent).
// Throws std::runtime_error for a non-square, odd or out-of-range lightmap.
ByteImage pack_lightmap(const FloatImage& lightmap, const ToneCurve& curve, const FloatImage* direction = nullptr);
// Inverse of pack_lightmap: RGB from the left half, A from the right half's
// G (the luma-heaviest channel, so the one least touched by chroma error).
// rgba: frame_width x frame_height pixels, 4 bytes each (alpha ignored).
// With `direction` the frame is read as directional_l1: u from the right
// half into `direction`, and A = the luminance of RGB (what the clients use).
FloatImage unpack_lightmap(const std::uint8_t* rgba, int frame_width, int frame_height, const ToneCurve& curve,
                           FloatImage* direction = nullptr);
inline FloatImage unpack_lightmap(const ByteImage& frame, const ToneCurve& curve, FloatImage* direction = nullptr) {
    return unpack_lightmap(frame.rgba.data(), frame.width, frame.height, curve, direction);
}

// BT.709 full range: Y = 0.2126 R + 0.7152 G + 0.0722 B, Cb = 128 + (B - Y) / 1.8556,
// Cr = 128 + (R - Y) / 1.5748 (8-bit values); chroma is the mean over each 2x2 block.
// Width and height must be even.
Yuv420 rgb_to_yuv420(const ByteImage& rgb);
// The inverse with nearest (replicated) chroma; strides in bytes per row.
ByteImage yuv420_to_rgb(const std::uint8_t* y, int y_stride, const std::uint8_t* u, int u_stride,
                        const std::uint8_t* v, int v_stride, int width, int height);

struct CodecOptions {
    int bitrate_kbps = 0;        // 0: constant quality (crf); > 0: ABR capped by a one-frame VBV
    float crf = 18.0f;           // used when bitrate_kbps == 0
    int fps = 30;                // nominal rate: timestamps, rate control, level
    int keyint = 0;              // > 0: an IDR at least every keyint frames; 0: only forced ones
    const char* preset = "veryfast";   // x264 preset (speed/size trade-off)
    // Constant quality: every frame at the quantizer the CRF gives a frame of
    // average complexity (x264 qcomp 1, no adaptive quantization). With x264's
    // defaults (qcomp 0.6, AQ) a frame that changes much is quantized coarser,
    // and each frame after it, however little changed, is spent refining it:
    // sending an unchanged lightmap again cost 15-38 KB a frame instead of
    // 26 B (docs/codec.md). false: x264's defaults (pictures, pixel streaming).
    bool steady_quantizer = true;
    // directional_l1 only: added to the quantizer of the gradient half's
    // macroblocks (6 = twice the quantizer step). The gradient only tilts a
    // rough specular lobe, and at one quantizer it cost more bits than RGB
    // (docs/codec.md, "The gradient's quantizer").
    float direction_qp_offset = 0.0f;
};

// The VUI tags written into the SPS (H.273 code points).
struct ColourTags {
    static constexpr int matrix = 1;        // BT.709
    static constexpr int primaries = 1;     // BT.709
    static constexpr int transfer = 13;     // IEC 61966-2-1 (sRGB): the canvas' own, so no conversion
    static constexpr bool full_range = true;
};

// H.264 level_idc (e.g. 40 for 4.0) for a width x height stream at fps:
// the lowest level from 3.1 up whose frame size, macroblock rate and
// dimension limits hold. Throws std::runtime_error if none up to 5.2 does.
int h264_level_for(int width, int height, int fps);

// qp_offset is added to the quantizer of every macroblock that lies wholly at
// x >= from_x: a frame's right part coded coarser (> 0) or finer.
struct RightPartQp {
    int from_x = 0;
    float qp_offset = 0.0f;
};

// H.264 for any even-sized 8-bit RGBA picture with the lightmap stream's
// settings (x264 low latency, VUI tags, Annex-B, SPS/PPS at each IDR). The
// lightmap stream uses it, and so does the pixel-streaming comparison.
class FrameEncoder {
public:
    // `right_part`: see RightPartQp.
    FrameEncoder(int width, int height, const CodecOptions& options = {}, RightPartQp right_part = {});
    ~FrameEncoder();
    FrameEncoder(const FrameEncoder&) = delete;
    FrameEncoder& operator=(const FrameEncoder&) = delete;

    // One picture in, its whole Annex-B access unit out (zero latency).
    std::vector<std::uint8_t> encode(const ByteImage& rgba, bool force_key, bool* is_key = nullptr);
    const std::string& codec_string() const { return codec_string_; }
    int width() const { return width_; }
    int height() const { return height_; }
    std::int64_t frames_encoded() const { return frames_; }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    int width_ = 0, height_ = 0;
    std::string codec_string_;
    std::int64_t frames_ = 0;
};

class LightmapEncoder {
public:
    // Opens libx264 for a lightmap_size x lightmap_size lightmap (even,
    // 16..4096). Throws std::runtime_error with x264's complaint on failure.
    LightmapEncoder(int lightmap_size, const CodecOptions& options = {}, const ToneCurve& curve = {},
                    FrameLayout layout = FrameLayout::RgbLeftAlphaRight);
    ~LightmapEncoder();
    LightmapEncoder(const LightmapEncoder&) = delete;
    LightmapEncoder& operator=(const LightmapEncoder&) = delete;

    // Encodes one frame and returns its whole Annex-B access unit (never
    // empty: zero latency, output order = input order). force_key makes it an
    // IDR preceded by SPS and PPS; use it for the first frame a client gets
    // (join) or after it fell behind. The first frame is always an IDR.
    // Call it only when texels changed; nothing is sent otherwise.
    std::vector<std::uint8_t> encode(const FloatImage& lightmap, bool force_key, bool* is_key = nullptr);
    // The directional_l1 layout's: with the gradient image (required there,
    // refused by the other layout).
    std::vector<std::uint8_t> encode(const FloatImage& lightmap, const FloatImage* direction, bool force_key,
                                     bool* is_key = nullptr);
    // Same, from a frame already made by pack_lightmap with this curve.
    std::vector<std::uint8_t> encode_packed(const ByteImage& frame, bool force_key, bool* is_key = nullptr);

    // "avc1.PPCCLL" from the SPS actually emitted (profile, constraints, level).
    const std::string& codec_string() const { return encoder_.codec_string(); }
    int frame_width() const { return 2 * size_; }
    int frame_height() const { return size_; }   // both layouts are 2N x N
    FrameLayout layout() const { return layout_; }
    int lightmap_size() const { return size_; }
    const ToneCurve& curve() const { return curve_; }
    std::int64_t frames_encoded() const { return encoder_.frames_encoded(); }
    // What the client needs before the first frame, as one JSON object (for
    // logs and tools; the wire hello is proto::Hello, fed from codec_string(),
    // frame_width/height() and curve().json()):
    // {"codec":"avc1.640028","codedWidth":..,"codedHeight":..,"lightmapSize":..,
    //  "frameLayout":"rgb_left_alpha_right" (or "directional_l1"),"toneCurve":{"type":"log1p","exposure":..,"white":..},
    //  "colour":{"matrix":"bt709","primaries":"bt709","transfer":"iec61966-2-1","fullRange":true}}
    std::string hello_json() const;

private:
    int size_ = 0;
    ToneCurve curve_;
    FrameLayout layout_ = FrameLayout::RgbLeftAlphaRight;
    FrameEncoder encoder_;
};

}  // namespace lc
