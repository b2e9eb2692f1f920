// lightcast.v1 text messages (streaming/protocol.h): both parsers never throw
// or crash, and whatever parses serializes to text that parses to the same
// message (to_json is a fixed point after one round).
#include "streaming/protocol.h"
#include "tests/fuzz/fuzz_check.h"

#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

using namespace lc::proto;

namespace {

template <class Message, class Parse>
void check_round_trip(const Message& message, Parse parse) {
    const std::string once = to_json(message);
    auto again = parse(once);
    LC_FUZZ_CHECK(std::holds_alternative<Message>(again), "a serialized message parses again");
    LC_FUZZ_CHECK(to_json(std::get<Message>(again)) == once, "serialization is stable after one round trip");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    auto client = parse_client_message(text);
    if (const auto* message = std::get_if<ClientMessage>(&client))
        check_round_trip(*message, [](std::string_view t) { return parse_client_message(t); });
    else
        LC_FUZZ_CHECK(!std::get<ParseError>(client).code.empty(), "every error has a code");
    auto server = parse_server_message(text);
    if (const auto* message = std::get_if<ServerMessage>(&server))
        check_round_trip(*message, [](std::string_view t) { return parse_server_message(t); });
    return 0;
}
