// The lightcast.v1 wire protocol (docs/protocol.md is the specification):
// typed messages <-> WebSocket text (JSON) and binary (lightmap frame) payloads.
//
// Pure code: no sockets, no GL, no threads, no global state. Every function
// depends only on its arguments, so the parsers can be fuzzed.
//
// Error handling:
//  - parse_* never throw (they are noexcept): malformed, oversized or unknown
//    input gives a ParseError whose `code` is an error code of docs/protocol.md
//    (kBadMessage, kTooLarge, kUnknownType, kUnsupportedVersion) and whose
//    `message` names the field, e.g. "camera.position: expected 3 finite numbers".
//  - to_json() does not validate: it writes what it is given (a non-finite
//    double becomes JSON null, which the peer rejects). Strings that are not
//    valid UTF-8 are written with U+FFFD replacements; it does not throw for them.
//  - encode_frame() throws std::invalid_argument for a header or payload that
//    parse_frame() would reject (programmer error on the sending side).
#pragma once

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace lc::proto {

constexpr const char* kSubprotocol = "lightcast.v1";
constexpr int kVersion = 1;

// Default limit for one client text message (hello.max_message_bytes).
constexpr std::size_t kDefaultMaxMessageBytes = 64 * 1024;
// JSON nesting deeper than this is rejected before parsing (bad_message).
constexpr int kMaxJsonDepth = 32;
// Largest integer a JavaScript number holds exactly: every integer field is <= this.
constexpr std::uint64_t kMaxSafeInteger = 9007199254740991ull;  // 2^53 - 1

// Error codes (ErrorMsg::code, ParseError::code).
constexpr const char* kBadMessage = "bad_message";                // not JSON, wrong field, bad value
constexpr const char* kTooLarge = "too_large";                    // over max_message_bytes
constexpr const char* kUnknownType = "unknown_type";              // "type" not known to v1
constexpr const char* kUnsupportedVersion = "unsupported_version";  // "v" present and not 1
constexpr const char* kUnauthorized = "unauthorized";             // light edit without the right token
constexpr const char* kBadLight = "bad_light";                    // light index out of range (server)
constexpr const char* kInternal = "internal";                     // server-side failure
constexpr const char* kRateLimited = "rate_limited";              // over the client's message or edit rate (server)

// WebSocket close codes the server uses (docs/protocol.md, "Closing").
constexpr int kCloseNormal = 1000;
constexpr int kCloseGoingAway = 1001;       // server shutting down
constexpr int kCloseProtocolError = 1002;   // WebSocket-level violation
constexpr int kCloseUnsupportedData = 1003; // binary message from a client
constexpr int kClosePolicy = 1008;          // too many errors / unauthorized edits
constexpr int kCloseTooBig = 1009;          // message over max_message_bytes
constexpr int kCloseInternal = 1011;

struct ParseError {
    std::string code;     // one of the error codes above
    std::string message;  // human readable, names the field
    bool operator==(const ParseError&) const = default;
};

// The close code the server sends for a client text message that failed to
// parse with this code, or 0 when it answers with an `error` and keeps the
// connection open (every code but too_large).
int close_code_for(std::string_view error_code) noexcept;

// Compares a client's token with the server's in time that depends only on
// their lengths, not on where they first differ (no timing oracle).
bool tokens_match(std::string_view given, std::string_view expected) noexcept;

// ---------------------------------------------------------------- server -> client

// The frame layouts (docs/codec.md): the lightmap's A for one eye, and the
// directional specular that every client evaluates for its own eye.
inline constexpr const char* kLayoutView = "rgb_left_alpha_right";
inline constexpr const char* kLayoutDirectional = "directional_l1";

// First message after the WebSocket opens (also after every reconnect).
struct Hello {
    int version = kVersion;
    std::uint64_t client_id = 0;                  // assigned by the server, <= kMaxSafeInteger
    std::string scene_url;                        // relative HTTP path of the atlased glTF, starts with '/'
    std::uint32_t lightmap_size = 0;              // N (square lightmap), 1..16384
    std::uint32_t frame_width = 0;                // 2N
    std::uint32_t frame_height = 0;               // N
    std::string frame_layout = kLayoutView;       // kLayoutView or kLayoutDirectional
    std::string codec;                            // RFC 6381 codec string, e.g. "avc1.640028"
    nlohmann::json tone_curve = nlohmann::json::object();  // open object with a string "type"
    double frame_rate = 0.0;                      // server frames per second, > 0
    std::uint64_t max_message_bytes = kDefaultMaxMessageBytes;  // limit for client text messages
    bool light_edits_need_token = true;
    bool operator==(const Hello&) const = default;
};

// Hello for a lightmap of n x n texels (frame 2n x n, 2n x 2n when
// directional), other fields defaulted.
Hello make_hello(std::uint32_t n, bool directional = false);

struct ServerStats {
    std::uint32_t clients = 0;
    std::uint64_t frames_sent = 0;     // to this client
    double bitrate_kbps = 0.0;         // kbit/s, >= 0, recent average to this client
    double fps = 0.0;                  // frames/s actually sent, >= 0
    std::uint64_t marked_texels = 0;   // texels recomputed in the last frame
    double lightmap_age_ms = 0.0;      // age of the oldest texel in the last frame, >= 0
    std::map<std::string, double> stage_ms;  // per-stage timing (ms, finite, >= 0)
    nlohmann::json extra = nlohmann::json::object();
    bool operator==(const ServerStats&) const = default;
};

struct ErrorMsg {
    std::string code;     // error code; a client must accept codes it does not know
    std::string message;  // human readable
    bool operator==(const ErrorMsg&) const = default;
};

// The server's whole light list, sent after hello and after every light edit,
// so clients compute direct light (and shadows) for the lights the lightmap
// was computed with.
enum class LightKind { Directional, Point, Spot };
const char* to_string(LightKind) noexcept;
struct LightState {
    LightKind kind{};
    std::string name;
    glm::dvec3 position{0.0};             // world, metres (point, spot)
    glm::dvec3 direction{0.0, -1.0, 0.0}; // unit, the way light travels (directional, spot)
    glm::dvec3 color{1.0};                // linear RGB, >= 0
    double intensity = 1.0;               // lux (directional) or candela (point, spot), >= 0
    double range = 0.0;                   // metres, 0 = infinite
    double inner_cone_deg = 0.0;          // spot, [0, outer]
    double outer_cone_deg = 45.0;         // spot, (0, 90]
    bool operator==(const LightState&) const = default;
};
struct LightsMsg {
    std::vector<LightState> lights;       // at most kMaxLightsInMessage
    bool operator==(const LightsMsg&) const = default;
};
constexpr std::size_t kMaxLightsInMessage = 256;

// ---------------------------------------------------------------- both ways

// Round-trip time: A sends ping{id, time = A's clock}; B answers
// pong{id, time = the ping's time (echoed), peer_time = B's clock}.
// RTT = A's clock on arrival - pong.time.
struct Ping {
    std::uint64_t id = 0;  // <= kMaxSafeInteger
    double time = 0.0;     // sender's monotonic clock, seconds, finite
    bool operator==(const Ping&) const = default;
};
struct Pong {
    std::uint64_t id = 0;    // the ping's id
    double time = 0.0;       // the ping's time, echoed
    double peer_time = 0.0;  // responder's monotonic clock, seconds, finite
    bool operator==(const Pong&) const = default;
};

// ---------------------------------------------------------------- client -> server

struct CameraMsg {
    glm::dvec3 position{0.0};                  // world, metres
    glm::dquat orientation{1.0, 0.0, 0.0, 0.0};  // camera-to-world, unit (normalized on parse); looks down -z
    double fov_y_deg = 60.0;                   // vertical, (0, 179)
    double aspect = 1.0;                       // width / height, (0, 20]
    double time = 0.0;                         // client monotonic clock, seconds, finite, >= 0
    double frame_interval = 0.0;               // seconds between camera messages, >= 0
    bool operator==(const CameraMsg&) const = default;
};



// Fields of a light; every one is optional in a change.
struct LightProps {
    std::optional<glm::dvec3> position;     // world, metres (point, spot)
    std::optional<glm::dvec3> direction;    // the way light travels, non-zero (normalized on parse)
    std::optional<glm::dvec3> color;        // linear RGB, each finite and >= 0
    std::optional<double> intensity;        // >= 0: lux (directional) or candela (point, spot)
    std::optional<double> range;            // metres, >= 0, 0 = infinite
    std::optional<double> inner_cone_deg;   // spot, [0, 90], <= outer
    std::optional<double> outer_cone_deg;   // spot, (0, 90]
    bool operator==(const LightProps&) const = default;
};
struct LightChange {
    std::uint32_t index = 0;  // light K of the scene's light list
    LightProps props;         // at least one field
    bool operator==(const LightChange&) const = default;
};
struct LightAdd {
    LightKind kind = LightKind::Point;
    LightProps props;  // directional: direction; point: position; spot: position and direction
    bool operator==(const LightAdd&) const = default;
};
struct LightRemove {
    std::uint32_t index = 0;
    bool operator==(const LightRemove&) const = default;
};
struct LightEdit {
    std::string token;  // "" when absent on the wire
    std::variant<LightChange, LightAdd, LightRemove> op;
    bool operator==(const LightEdit&) const = default;
};

struct ClientStats {
    double fps = 0.0;                 // frames drawn per second, >= 0
    std::uint64_t decoded_frames = 0; // lightmap frames decoded since hello
    std::uint64_t dropped_frames = 0; // lightmap frames received but not decoded/shown
    double last_frame_age_ms = 0.0;   // time since the last lightmap frame arrived, >= 0
    nlohmann::json extra = nlohmann::json::object();
    bool operator==(const ClientStats&) const = default;
};

using ClientMessage = std::variant<CameraMsg, LightEdit, ClientStats, Ping, Pong>;
using ServerMessage = std::variant<Hello, ServerStats, ErrorMsg, LightsMsg, Ping, Pong>;

// ---------------------------------------------------------------- JSON text

std::string to_json(const Hello&);
std::string to_json(const ServerStats&);
std::string to_json(const ErrorMsg&);
std::string to_json(const LightsMsg&);
std::string to_json(const Ping&);
std::string to_json(const Pong&);
std::string to_json(const CameraMsg&);
std::string to_json(const LightEdit&);
std::string to_json(const ClientStats&);
std::string to_json(const ClientMessage&);
std::string to_json(const ServerMessage&);

// One client text message (server side). Never throws. text.size() > max_bytes
// -> too_large (checked before anything else); nesting deeper than
// kMaxJsonDepth -> bad_message (checked before JSON parsing).
std::variant<ClientMessage, ParseError> parse_client_message(
    std::string_view text, std::size_t max_bytes = kDefaultMaxMessageBytes) noexcept;

// One server text message (client side, e.g. the server's tests). Never throws.
std::variant<ServerMessage, ParseError> parse_server_message(
    std::string_view text, std::size_t max_bytes = 1024 * 1024) noexcept;

// ---------------------------------------------------------------- binary frames

// Little-endian, kFrameHeaderSize bytes, then one H.264 Annex-B access unit:
//   0  magic "LCF1"      4
//   4  header_size u16   (36 in v1; a reader skips bytes past the fields it knows)
//   6  flags u16         bit 0 key frame, bit 1 pose_time valid, others 0 (ignored on read)
//   8  frame_number u32
//  12  server_time_us u64
//  20  pose_time f64     client time of the camera pose of the specular part, or 0
//  28  marked_texels u32
//  32  payload_size u32  bytes after the header; the message is header_size + payload_size
constexpr std::size_t kFrameHeaderSize = 36;
constexpr std::uint8_t kFrameMagic[4] = {'L', 'C', 'F', '1'};
constexpr std::uint16_t kFlagKeyFrame = 1u << 0;
constexpr std::uint16_t kFlagPoseTime = 1u << 1;

struct FrameHeader {
    bool key_frame = false;
    bool has_pose_time = false;        // pose_time is a CameraMsg::time
    std::uint32_t frame_number = 0;
    std::uint64_t server_time_us = 0;  // server monotonic clock, microseconds
    double pose_time = 0.0;            // finite; 0 when !has_pose_time
    std::uint32_t marked_texels = 0;
    bool operator==(const FrameHeader&) const = default;
};

struct ParsedFrame {
    FrameHeader header;
    std::span<const std::uint8_t> payload;  // points into the parsed bytes
};

// Throws std::invalid_argument when the access unit is empty, over 4 GiB,
// lacks an Annex-B start code, or pose_time is not finite (or non-zero
// without has_pose_time).
std::vector<std::uint8_t> encode_frame(const FrameHeader& header, std::span<const std::uint8_t> access_unit);

// Never throws. Errors (code bad_message, message starting "frame"): shorter
// than a header, bad magic, header_size < 36, size != header_size + payload_size,
// empty payload, no Annex-B start code, non-finite pose_time (read only when
// flag bit 1 is set; otherwise pose_time is 0). Unknown flag bits are ignored.
// Header bytes past the 36 known ones (header_size > 36) are skipped.
std::variant<ParsedFrame, ParseError> parse_frame(std::span<const std::uint8_t> bytes) noexcept;

}  // namespace lc::proto
