// A libavcodec H.264 decoder for tests: Annex-B access units in, RGB out
// through the codec's own BT.709 full-range conversion.
#pragma once

#include "streaming/lightmap_codec.h"

#include <catch2/catch.hpp>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavutil/frame.h>
#include <libavutil/pixfmt.h>
}

#include <algorithm>
#include <cstdint>
#include <vector>

namespace lc::test {

class Decoder {
public:
    Decoder() {
        const AVCodec* codec = avcodec_find_decoder(AV_CODEC_ID_H264);
        REQUIRE(codec != nullptr);
        ctx_ = avcodec_alloc_context3(codec);
        ctx_->thread_count = 1;   // frame threads would delay output
        ctx_->flags |= AV_CODEC_FLAG_LOW_DELAY;
        REQUIRE(avcodec_open2(ctx_, codec, nullptr) == 0);
        frame_ = av_frame_alloc();
        packet_ = av_packet_alloc();
    }
    ~Decoder() {
        av_packet_free(&packet_);
        av_frame_free(&frame_);
        avcodec_free_context(&ctx_);
    }
    // Sends one access unit; returns true and fills `rgb` if a picture came
    // out right away (it must, for a zero-latency stream).
    bool decode(const std::vector<std::uint8_t>& au, ByteImage& rgb) {
        REQUIRE(av_new_packet(packet_, int(au.size())) == 0);
        std::copy(au.begin(), au.end(), packet_->data);
        const int sent = avcodec_send_packet(ctx_, packet_);
        av_packet_unref(packet_);
        REQUIRE(sent == 0);
        const int got = avcodec_receive_frame(ctx_, frame_);
        if (got == AVERROR(EAGAIN)) return false;
        REQUIRE(got == 0);
        REQUIRE((frame_->format == AV_PIX_FMT_YUV420P || frame_->format == AV_PIX_FMT_YUVJ420P));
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
    bool last_key = false;
    int range = 0, matrix = 0, primaries = 0, transfer = 0;

private:
    AVCodecContext* ctx_ = nullptr;
    AVFrame* frame_ = nullptr;
    AVPacket* packet_ = nullptr;
};

}  // namespace lc::test
