// The tests decode with the library's libavcodec decoder (streaming/h264_decoder.h).
#pragma once

#include "streaming/h264_decoder.h"

namespace lc::test {
using Decoder = H264Decoder;
}  // namespace lc::test
