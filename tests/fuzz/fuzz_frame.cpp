// Binary lightmap frames (streaming/protocol.h): parse_frame never crashes or
// reads past the message, and a frame it accepts encodes back to the same
// header and payload.
#include "streaming/protocol.h"
#include "tests/fuzz/fuzz_check.h"

#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

using namespace lc::proto;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // A copy of exactly `size` bytes, so ASan catches any read past the end.
    const std::vector<std::uint8_t> bytes(data, data + size);
    auto parsed = parse_frame(bytes);
    const auto* frame = std::get_if<ParsedFrame>(&parsed);
    if (!frame) return 0;
    LC_FUZZ_CHECK(frame->payload.data() >= bytes.data() &&
                      frame->payload.data() + frame->payload.size() <= bytes.data() + bytes.size(),
                  "the payload lies inside the message");
    const std::vector<std::uint8_t> encoded = encode_frame(frame->header, frame->payload);
    auto again = parse_frame(encoded);
    const auto* frame2 = std::get_if<ParsedFrame>(&again);
    LC_FUZZ_CHECK(frame2, "an encoded frame parses");
    LC_FUZZ_CHECK(frame2->header == frame->header, "the header survives a round trip");
    LC_FUZZ_CHECK(frame2->payload.size() == frame->payload.size() &&
                      std::memcmp(frame2->payload.data(), frame->payload.data(), frame->payload.size()) == 0,
                  "the payload survives a round trip");
    return 0;
}
