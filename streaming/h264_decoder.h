// An H.264 decoder (libavcodec): Annex-B access units of the lightmap stream
// in, RGB out through the codec's own BT.709 full-range conversion
// (yuv420_to_rgb), as a client would see the frame. Built only where
// libavcodec is installed (LC_HAVE_H264_DECODER): the tests need it, and
// `bench sweep` and `bench stream` use it to score what the codec loses; the
// server does not.
#pragma once

#include "streaming/lightmap_codec.h"

#include <cstdint>
#include <vector>

struct AVCodecContext;
struct AVFrame;
struct AVPacket;

namespace lc {

class H264Decoder {
public:
    H264Decoder();   // throws std::runtime_error if libavcodec has no H.264 decoder
    ~H264Decoder();
    H264Decoder(const H264Decoder&) = delete;
    H264Decoder& operator=(const H264Decoder&) = delete;

    // Sends one access unit; returns true and fills `rgb` if a picture came
    // out right away (it must, for a zero-latency stream). Throws on a
    // stream libavcodec rejects.
    bool decode(const std::vector<std::uint8_t>& au, ByteImage& rgb);

    // Of the last picture: whether it was a key frame, and its colour tags
    // (libavutil's AVColorRange, AVColorSpace, AVColorPrimaries, AVColorTransferCharacteristic).
    bool last_key = false;
    int range = 0, matrix = 0, primaries = 0, transfer = 0;

private:
    void release();   // the destructor's work, also for a constructor that throws

    AVCodecContext* ctx_ = nullptr;
    AVFrame* frame_ = nullptr;
    AVPacket* packet_ = nullptr;
};

// The lightmap a client gets from this key frame (an access unit of
// LightmapEncoder with `curve`): decoded by a fresh decoder, unpacked; with
// `direction`, as the directional_l1 layout (the gradient goes there).
FloatImage decoded_key_frame(const std::vector<std::uint8_t>& key_frame, const ToneCurve& curve,
                             FloatImage* direction = nullptr);

}  // namespace lc
