#include "streaming/h264_decoder.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavutil/frame.h>
#include <libavutil/pixfmt.h>
}

#include <algorithm>
#include <stdexcept>
#include <string>

namespace lc {

H264Decoder::H264Decoder() {
    const AVCodec* codec = avcodec_find_decoder(AV_CODEC_ID_H264);
    if (!codec) throw std::runtime_error("H264Decoder: libavcodec has no H.264 decoder");
    ctx_ = avcodec_alloc_context3(codec);
    frame_ = av_frame_alloc();
    packet_ = av_packet_alloc();
    if (!ctx_ || !frame_ || !packet_) {
        release();
        throw std::runtime_error("H264Decoder: out of memory");
    }
    ctx_->thread_count = 1;   // frame threads would delay output
    ctx_->flags |= AV_CODEC_FLAG_LOW_DELAY;
    if (avcodec_open2(ctx_, codec, nullptr) != 0) {
        release();
        throw std::runtime_error("H264Decoder: cannot open the H.264 decoder");
    }
}

H264Decoder::~H264Decoder() { release(); }

void H264Decoder::release() {
    av_packet_free(&packet_);
    av_frame_free(&frame_);
    avcodec_free_context(&ctx_);
}

bool H264Decoder::decode(const std::vector<std::uint8_t>& au, ByteImage& rgb) {
    if (av_new_packet(packet_, int(au.size())) != 0) throw std::runtime_error("H264Decoder: out of memory");
    std::copy(au.begin(), au.end(), packet_->data);
    const int sent = avcodec_send_packet(ctx_, packet_);
    av_packet_unref(packet_);
    if (sent != 0) throw std::runtime_error("H264Decoder: the decoder rejected an access unit (" + std::to_string(sent) + ")");
    const int got = avcodec_receive_frame(ctx_, frame_);
    if (got == AVERROR(EAGAIN)) return false;
    if (got != 0) throw std::runtime_error("H264Decoder: decoding failed (" + std::to_string(got) + ")");
    if (frame_->format != AV_PIX_FMT_YUV420P && frame_->format != AV_PIX_FMT_YUVJ420P) {
        av_frame_unref(frame_);
        throw std::runtime_error("H264Decoder: not a 4:2:0 8-bit picture");
    }
    last_key = frame_->key_frame != 0;
    range = frame_->color_range;
    matrix = frame_->colorspace;
    primaries = frame_->color_primaries;
    transfer = frame_->color_trc;
    rgb = yuv420_to_rgb(frame_->data[0], frame_->linesize[0], frame_->data[1], frame_->linesize[1], frame_->data[2],
                        frame_->linesize[2], frame_->width, frame_->height);
    av_frame_unref(frame_);
    return true;
}

FloatImage decoded_key_frame(const std::vector<std::uint8_t>& key_frame, const ToneCurve& curve, FloatImage* direction) {
    H264Decoder decoder;
    ByteImage rgb;
    if (!decoder.decode(key_frame, rgb)) throw std::runtime_error("decoded_key_frame: the key frame gave no picture");
    return unpack_lightmap(rgb, curve, direction);
}

}  // namespace lc
