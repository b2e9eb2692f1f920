// lightcast.v1 wire protocol (streaming/protocol.h, docs/protocol.md): round
// trips, every validation error, binary frames, hostile input and a
// deterministic fuzz run. Pure code: no GL, no sockets.
#include "streaming/protocol.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

using namespace lc::proto;
using nlohmann::json;

namespace {

template <class T>
T client_ok(std::string_view text) {
    auto r = parse_client_message(text);
    if (const auto* e = std::get_if<ParseError>(&r)) FAIL(e->code << ": " << e->message << "\n  in " << text);
    const auto& m = std::get<ClientMessage>(r);
    REQUIRE(std::holds_alternative<T>(m));
    return std::get<T>(m);
}

template <class T>
T server_ok(std::string_view text) {
    auto r = parse_server_message(text);
    if (const auto* e = std::get_if<ParseError>(&r)) FAIL(e->code << ": " << e->message << "\n  in " << text);
    const auto& m = std::get<ServerMessage>(r);
    REQUIRE(std::holds_alternative<T>(m));
    return std::get<T>(m);
}

ParseError client_err(std::string_view text, std::size_t max_bytes = kDefaultMaxMessageBytes) {
    auto r = parse_client_message(text, max_bytes);
    if (!std::holds_alternative<ParseError>(r)) FAIL("expected an error for " << text);
    return std::get<ParseError>(r);
}

ParseError server_err(std::string_view text) {
    auto r = parse_server_message(text);
    if (!std::holds_alternative<ParseError>(r)) FAIL("expected an error for " << text);
    return std::get<ParseError>(r);
}

ParseError frame_err(const std::vector<std::uint8_t>& bytes) {
    auto r = parse_frame(bytes);
    if (!std::holds_alternative<ParseError>(r)) FAIL("expected a frame error");
    return std::get<ParseError>(r);
}

CameraMsg sample_camera() {
    CameraMsg c;
    c.position = {1.25, -0.5, 3.0};
    c.orientation = glm::dquat(1.0, 0.0, 0.0, 0.0);
    c.fov_y_deg = 55.0;
    c.aspect = 16.0 / 9.0;
    c.time = 12.345678901234;
    c.frame_interval = 1.0 / 60.0;
    return c;
}

json camera_json() { return json::parse(to_json(sample_camera())); }

const std::vector<std::uint8_t> kAu = {0, 0, 0, 1, 0x65, 0x88, 0x84, 0x00, 0x33};

FrameHeader sample_header() {
    FrameHeader h;
    h.key_frame = true;
    h.has_pose_time = true;
    h.frame_number = 0x01020304;
    h.server_time_us = 0x1122334455667788ull;
    h.pose_time = 1.5;
    h.marked_texels = 4096;
    return h;
}

}  // namespace

TEST_CASE("protocol: client messages survive to_json and parse", "[protocol]") {
    SECTION("camera") {
        const CameraMsg c = sample_camera();
        CHECK(client_ok<CameraMsg>(to_json(c)) == c);
        // A non-axis orientation comes back equal up to the renormalisation.
        CameraMsg r = c;
        r.orientation = glm::normalize(glm::dquat(0.9, 0.1, -0.3, 0.2));
        const CameraMsg back = client_ok<CameraMsg>(to_json(r));
        CHECK(back.orientation.w == Approx(r.orientation.w).margin(1e-15));
        CHECK(back.orientation.x == Approx(r.orientation.x).margin(1e-15));
        CHECK(back.orientation.y == Approx(r.orientation.y).margin(1e-15));
        CHECK(back.orientation.z == Approx(r.orientation.z).margin(1e-15));
        CHECK(back.position == r.position);
    }
    SECTION("light change / add / remove") {
        LightEdit change{"s3cret", LightChange{3, {}}};
        std::get<LightChange>(change.op).props.intensity = 2.5;
        std::get<LightChange>(change.op).props.color = glm::dvec3(1.0, 0.5, 0.25);
        CHECK(client_ok<LightEdit>(to_json(change)) == change);

        LightAdd spot{LightKind::Spot, {}};
        spot.props.position = glm::dvec3(0.0, 1.9, 0.0);
        spot.props.direction = glm::dvec3(0.0, -1.0, 0.0);
        spot.props.color = glm::dvec3(1.0, 0.9, 0.8);
        spot.props.intensity = 10.0;
        spot.props.range = 0.0;
        spot.props.inner_cone_deg = 30.0;
        spot.props.outer_cone_deg = 45.0;
        const LightEdit add{"", spot};
        CHECK(client_ok<LightEdit>(to_json(add)) == add);

        LightAdd sun{LightKind::Directional, {}};
        sun.props.direction = glm::dvec3(1.0, 0.0, 0.0);
        CHECK(client_ok<LightEdit>(to_json(LightEdit{"t", sun})) == LightEdit{"t", sun});
        LightAdd point{LightKind::Point, {}};
        point.props.position = glm::dvec3(0.5, 1.0, -2.0);
        CHECK(client_ok<LightEdit>(to_json(LightEdit{"t", point})) == LightEdit{"t", point});

        const LightEdit remove{"t", LightRemove{7}};
        CHECK(client_ok<LightEdit>(to_json(remove)) == remove);
    }
    SECTION("stats, ping, pong") {
        ClientStats s{59.9, 1200, 3, 16.5, json{{"decoder", "webcodecs"}, {"gpu", {{"ms", 2.0}}}}};
        CHECK(client_ok<ClientStats>(to_json(s)) == s);
        ClientStats plain{30.0, 0, 0, 0.0};
        CHECK(client_ok<ClientStats>(to_json(plain)) == plain);
        const Ping p{42, 1234.5};
        CHECK(client_ok<Ping>(to_json(p)) == p);
        const Pong q{42, 1234.5, 99.25};
        CHECK(client_ok<Pong>(to_json(q)) == q);
    }
    SECTION("through the variant") {
        const ClientMessage m = sample_camera();
        auto r = parse_client_message(to_json(m));
        REQUIRE(std::holds_alternative<ClientMessage>(r));
        CHECK(std::get<ClientMessage>(r) == m);
    }
}

TEST_CASE("protocol: server messages survive to_json and parse", "[protocol]") {
    Hello h = make_hello(1024);
    h.client_id = 17;
    h.tone_curve["extra_knob"] = json::array({1, 2, 3});
    h.light_edits_need_token = false;
    CHECK(server_ok<Hello>(to_json(h)) == h);
    CHECK(h.frame_width == 2048);
    CHECK(h.frame_height == 1024);

    ServerStats s;
    s.clients = 2;
    s.frames_sent = 3600;
    s.bitrate_kbps = 2500.5;
    s.fps = 29.97;
    s.marked_texels = 12345;
    s.lightmap_age_ms = 250.0;
    s.stage_ms = {{"mark", 0.4}, {"gi", 7.25}, {"encode", 3.0}};
    s.extra = json{{"gpu", "llvmpipe"}};
    CHECK(server_ok<ServerStats>(to_json(s)) == s);

    const ErrorMsg e{kUnauthorized, "light edits need the server's token"};
    CHECK(server_ok<ErrorMsg>(to_json(e)) == e);
    CHECK(server_ok<Ping>(to_json(Ping{1, 0.5})) == Ping{1, 0.5});
    CHECK(server_ok<Pong>(to_json(Pong{1, 0.5, 7.0})) == Pong{1, 0.5, 7.0});

    LightsMsg lights;
    LightState spot;
    spot.kind = LightKind::Spot;
    spot.name = "lamp";
    spot.position = {0.0, 1.98, 0.0};
    spot.direction = {0.0, -1.0, 0.0};
    spot.color = {1.0, 0.85, 0.6};
    spot.intensity = 12.0;
    spot.inner_cone_deg = 20.0;
    spot.outer_cone_deg = 40.0;
    LightState sun;
    sun.kind = LightKind::Directional;
    sun.direction = {0.6, -0.8, 0.0};
    lights.lights = {spot, sun};
    CHECK(server_ok<LightsMsg>(to_json(lights)) == lights);
    CHECK(server_ok<LightsMsg>(to_json(LightsMsg{})).lights.empty());

    const ServerMessage m = s;
    auto r = parse_server_message(to_json(m));
    REQUIRE(std::holds_alternative<ServerMessage>(r));
    CHECK(std::get<ServerMessage>(r) == m);
}

TEST_CASE("protocol: a bad lights message is a named error", "[protocol]") {
    auto error_of = [](const std::string& text) {
        auto r = parse_server_message(text);
        REQUIRE(std::holds_alternative<ParseError>(r));
        return std::get<ParseError>(r).message;
    };
    CHECK(error_of(R"({"type":"lights"})") == "lights.lights: missing");
    CHECK(error_of(R"({"type":"lights","lights":{}})") == "lights.lights: expected an array");
    CHECK(error_of(R"({"type":"lights","lights":[7]})") == "lights.lights[0]: expected an object");
    CHECK(error_of(R"({"type":"lights","lights":[{"kind":"laser"}]})") == "lights.lights[0].kind: expected directional, point or spot");
    CHECK(error_of(R"({"type":"lights","lights":[{"kind":"spot","direction":[0,0,0]}]})") ==
          "lights.lights[0].direction: expected a non-zero vector");
    CHECK(error_of(R"({"type":"lights","lights":[{"kind":"spot","inner_cone_deg":50}]})") ==
          "lights.lights[0].inner_cone_deg: must not exceed outer_cone_deg");
    json many = {{"type", "lights"}, {"lights", json::array()}};
    for (int i = 0; i < 257; ++i) many["lights"].push_back({{"kind", "point"}});
    CHECK(error_of(many.dump()) == "lights.lights: more than 256 lights");
    // Missing fields take the defaults of an added light.
    auto r = parse_server_message(R"({"type":"lights","lights":[{"kind":"point","position":[1,2,3]}]})");
    REQUIRE(std::holds_alternative<ServerMessage>(r));
    const auto& l = std::get<LightsMsg>(std::get<ServerMessage>(r)).lights.at(0);
    CHECK(l.intensity == 1.0);
    CHECK(l.color == glm::dvec3(1.0));
    CHECK(l.position == glm::dvec3(1, 2, 3));
}

TEST_CASE("protocol: parsing normalises and ignores unknown fields", "[protocol]") {
    json cam = camera_json();
    cam["orientation"] = {0.0, 0.0, 0.0, 2.0};
    cam["future_field"] = {{"anything", true}};
    cam.erase("v");  // "v" is optional
    const CameraMsg c = client_ok<CameraMsg>(cam.dump());
    CHECK(c.orientation == glm::dquat(1.0, 0.0, 0.0, 0.0));

    const LightEdit e = client_ok<LightEdit>(
        R"({"type":"light","op":"add","kind":"directional","direction":[0,-2,0]})");
    CHECK(e.token.empty());
    CHECK(std::get<LightAdd>(e.op).props.direction == glm::dvec3(0.0, -1.0, 0.0));

    // Integers are fine where numbers are expected.
    CHECK(client_ok<Ping>(R"({"type":"ping","id":5,"time":3})").time == 3.0);
    // Unknown server error codes are accepted (forward compatibility).
    CHECK(server_ok<ErrorMsg>(R"({"type":"error","code":"new_code","message":"m"})").code == "new_code");
}

TEST_CASE("protocol: every validation error is named", "[protocol]") {
    struct Case {
        const char* what;
        std::function<void(json&)> mutate;
        const char* code;
        const char* message;
    };
    const std::vector<Case> camera_cases = {
        {"missing position", [](json& j) { j.erase("position"); }, kBadMessage, "camera.position: missing"},
        {"position wrong type", [](json& j) { j["position"] = "here"; }, kBadMessage,
         "camera.position: expected 3 finite numbers"},
        {"position too short", [](json& j) { j["position"] = {1, 2}; }, kBadMessage,
         "camera.position: expected 3 finite numbers"},
        {"position holds a string", [](json& j) { j["position"] = {1, "2", 3}; }, kBadMessage,
         "camera.position: expected 3 finite numbers"},
        {"orientation 3 numbers", [](json& j) { j["orientation"] = {0, 0, 1}; }, kBadMessage,
         "camera.orientation: expected 4 finite numbers"},
        {"zero quaternion", [](json& j) { j["orientation"] = {0, 0, 0, 0}; }, kBadMessage,
         "camera.orientation: expected a non-zero quaternion"},
        {"fov 0", [](json& j) { j["fov_y_deg"] = 0; }, kBadMessage, "camera.fov_y_deg: expected a number in (0, 179)"},
        {"fov 179", [](json& j) { j["fov_y_deg"] = 179; }, kBadMessage, "camera.fov_y_deg"},
        {"fov string", [](json& j) { j["fov_y_deg"] = "60"; }, kBadMessage, "camera.fov_y_deg: expected a number"},
        {"aspect 0", [](json& j) { j["aspect"] = 0; }, kBadMessage, "camera.aspect: expected a number in (0, 20]"},
        {"aspect 21", [](json& j) { j["aspect"] = 21; }, kBadMessage, "camera.aspect"},
        {"negative interval", [](json& j) { j["frame_interval"] = -0.01; }, kBadMessage,
         "camera.frame_interval: expected a number >= 0"},
        {"missing time", [](json& j) { j.erase("time"); }, kBadMessage, "camera.time: missing"},
        {"null time (what NaN becomes)", [](json& j) { j["time"] = nullptr; }, kBadMessage,
         "camera.time: expected a number"},
        {"v 2", [](json& j) { j["v"] = 2; }, kUnsupportedVersion, "camera.v: unsupported version 2"},
    };
    for (const auto& c : camera_cases) {
        INFO(c.what);
        json j = camera_json();
        c.mutate(j);
        const ParseError e = client_err(j.dump());
        CHECK(e.code == c.code);
        CHECK_THAT(e.message, Catch::StartsWith(c.message));
        CHECK(close_code_for(e.code) == 0);
    }

    SECTION("infinity: 1e999 overflows a double and is rejected as not valid JSON") {
        // nlohmann 3.11 refuses numbers that overflow (out_of_range.406); the
        // finiteness checks stay for any other route to inf.
        std::string text = camera_json().dump();
        const auto at = text.find("1.25");
        REQUIRE(at != std::string::npos);
        text.replace(at, 4, "1e999");
        ParseError e = client_err(text);
        CHECK(e.code == kBadMessage);
        CHECK_THAT(e.message, Catch::StartsWith("message: not valid JSON (number overflow"));
        CHECK_THAT(client_err(R"({"type":"ping","id":1,"time":-1e999})").message,
                   Catch::StartsWith("message: not valid JSON (number overflow"));
        // 1e308 is finite and fine; an fov of 1e308 is out of range.
        json j = camera_json();
        j["fov_y_deg"] = 1e308;
        CHECK_THAT(client_err(j.dump()).message, Catch::StartsWith("camera.fov_y_deg: expected a number in (0, 179)"));
    }

    SECTION("light edits") {
        const std::vector<std::pair<const char*, const char*>> cases = {
            {R"({"type":"light","op":"change","index":0,"intensity":-1})", "light.intensity: expected a number >= 0"},
            {R"({"type":"light","op":"change","index":-1,"intensity":1})", "light.index: expected an integer >= 0"},
            {R"({"type":"light","op":"change","index":1.5,"intensity":1})", "light.index: expected an integer >= 0"},
            {R"({"type":"light","op":"change","index":4294967296,"intensity":1})", "light.index: expected an integer <="},
            {R"({"type":"light","op":"change","intensity":1})", "light.index: missing"},
            {R"({"type":"light","op":"change","index":0})", "light: change needs at least one of"},
            {R"({"type":"light","op":"change","index":0,"color":[1,-1,1]})", "light.color: expected 3 finite numbers >= 0"},
            {R"({"type":"light","op":"change","index":0,"direction":[0,0,0]})", "light.direction: expected a non-zero vector"},
            {R"({"type":"light","op":"change","index":0,"range":-2})", "light.range: expected a number >= 0"},
            {R"({"type":"light","op":"change","index":0,"outer_cone_deg":0})", "light.outer_cone_deg: expected a number in (0, 90]"},
            {R"({"type":"light","op":"change","index":0,"inner_cone_deg":50,"outer_cone_deg":40})",
             "light.inner_cone_deg: must not exceed outer_cone_deg"},
            {R"({"type":"light","op":"add","kind":"lamp","position":[0,0,0]})", "light.kind: expected directional, point or spot"},
            {R"({"type":"light","op":"add","kind":"spot","position":[0,1,0]})", "light.direction: missing (needed by spot)"},
            {R"({"type":"light","op":"add","kind":"point"})", "light.position: missing (needed by point)"},
            {R"({"type":"light","op":"add","kind":"directional"})", "light.direction: missing (needed by directional)"},
            {R"({"type":"light","op":"paint"})", "light.op: expected change, add or remove"},
            {R"({"type":"light","op":"remove"})", "light.index: missing"},
            {R"({"type":"light","token":5,"op":"remove","index":0})", "light.token: expected a string"},
        };
        for (const auto& [text, message] : cases) {
            INFO(text);
            const ParseError e = client_err(text);
            CHECK(e.code == kBadMessage);
            CHECK_THAT(e.message, Catch::StartsWith(message));
        }
    }

    SECTION("stats, ping, pong") {
        CHECK(client_err(R"({"type":"stats","fps":-1,"decoded_frames":0,"dropped_frames":0,"last_frame_age_ms":0})")
                  .message.starts_with("stats.fps: expected a number >= 0"));
        CHECK(client_err(R"({"type":"stats","fps":1,"decoded_frames":0,"dropped_frames":0,"last_frame_age_ms":0,"extra":[]})")
                  .message == "stats.extra: expected an object");
        CHECK(client_err(R"({"type":"stats","fps":1,"dropped_frames":0,"last_frame_age_ms":0})").message ==
              "stats.decoded_frames: missing");
        CHECK(client_err(R"({"type":"ping","id":9007199254740992,"time":0})").message.starts_with("ping.id: expected an integer <="));
        CHECK(client_err(R"({"type":"pong","id":1,"time":0})").message == "pong.peer_time: missing");
    }

    SECTION("envelope") {
        ParseError e = client_err(R"({"type":"teleport"})");
        CHECK(e.code == kUnknownType);
        CHECK(e.message == "message.type: unknown type 'teleport' for a client message");
        // Server-only types are unknown from a client, and the other way round.
        CHECK(client_err(to_json(make_hello(8))).code == kUnknownType);
        CHECK(server_err(to_json(sample_camera())).code == kUnknownType);
        CHECK(client_err(R"({"position":[0,0,0]})").message == "message.type: missing");
        CHECK(client_err(R"({"type":7})").message == "message.type: expected a string");
        e = client_err("camera please");
        CHECK(e.code == kBadMessage);
        CHECK_THAT(e.message, Catch::StartsWith("message: not valid JSON (parse error at line 1, column 1: syntax error"));
        CHECK_THAT(client_err("").message, Catch::StartsWith("message: not valid JSON"));
        CHECK_THAT(client_err(R"({"type":"ping","id":1,"time":0} trailing)").message,
                   Catch::StartsWith("message: not valid JSON"));
        CHECK(client_err(R"(["type","ping"])").message == "message: expected a JSON object");
        CHECK(client_err("42").message == "message: expected a JSON object");
        CHECK_THAT(client_err("\"\xff\xfe\"").message, Catch::StartsWith("message: not valid JSON"));  // bad UTF-8
        // The error text may quote the bad bytes; to_json(ErrorMsg) still gives valid UTF-8 JSON.
        const std::string reply = to_json(ErrorMsg{e.code, client_err("{\"type\":\xff}").message});
        CHECK(json::accept(reply));
        CHECK(client_err(R"({"type":"ping","v":"1","id":1,"time":0})").code == kUnsupportedVersion);
    }

    SECTION("server side messages") {
        json h = json::parse(to_json(make_hello(256)));
        json bad = h;
        bad["frame_width"] = 256;
        CHECK(server_err(bad.dump()).message == "hello.frame_width: expected frame 2N x N for lightmap_size N");
        bad = h;
        bad["tone_curve"] = {{"exposure", 1.0}};
        CHECK(server_err(bad.dump()).message == "hello.tone_curve.type: expected a string");
        bad = h;
        bad.erase("tone_curve");
        CHECK(server_err(bad.dump()).message == "hello.tone_curve: missing");
        bad = h;
        bad["scene_url"] = "http://elsewhere/scene.gltf";
        CHECK(server_err(bad.dump()).message == "hello.scene_url: expected a path starting with '/'");
        bad = h;
        bad["frame_rate"] = 0;
        CHECK(server_err(bad.dump()).message.starts_with("hello.frame_rate: expected a number in (0, 1000]"));
        bad = h;
        bad["light_edits_need_token"] = 1;
        CHECK(server_err(bad.dump()).message == "hello.light_edits_need_token: expected true or false");
        CHECK(server_err(R"({"type":"stats","clients":1,"frames_sent":0,"bitrate_kbps":0,"fps":0,"marked_texels":0,)"
                         R"("lightmap_age_ms":0,"stage_ms":{"gi":-1}})")
                  .message == "stats.stage_ms.gi: expected a finite number >= 0");
        CHECK(server_err(R"({"type":"error","code":"","message":"x"})").message == "error.code: expected a non-empty string");
    }
}

TEST_CASE("protocol: size and nesting limits come before parsing", "[protocol]") {
    const std::string ping = to_json(Ping{1, 2.0});
    CHECK(std::holds_alternative<ClientMessage>(parse_client_message(ping, ping.size())));
    const ParseError e = client_err(ping, ping.size() - 1);
    CHECK(e.code == kTooLarge);
    CHECK(close_code_for(e.code) == kCloseTooBig);

    // 100000-deep arrays: too large for the default limit, and rejected
    // without recursion even when the limit allows them.
    const std::string deep = std::string(100000, '[') + std::string(100000, ']');
    CHECK(client_err(deep).code == kTooLarge);
    const ParseError d = client_err(deep, deep.size());
    CHECK(d.code == kBadMessage);
    CHECK(d.message == "message: JSON nested deeper than 32 levels");
    const std::string deep_obj = std::string(50000, '{');  // unbalanced too
    CHECK(client_err(deep_obj, deep_obj.size()).message == "message: JSON nested deeper than 32 levels");

    // Brackets inside strings do not count, escaped quotes do not end strings.
    json j = json::parse(ping);
    j["note"] = std::string(1000, '[') + "\\\"" + std::string(1000, '{');
    CHECK(client_ok<Ping>(j.dump()) == Ping{1, 2.0});
    // 32 levels are fine.
    j = json::parse(ping);
    json nest = 1;
    for (int i = 0; i < 31; ++i) nest = json::array({nest});
    j["extra"] = nest;
    CHECK(client_ok<Ping>(j.dump()) == Ping{1, 2.0});
    j["extra"] = json::array({nest});
    CHECK(client_err(j.dump()).message == "message: JSON nested deeper than 32 levels");
}

TEST_CASE("protocol: binary frame layout and round trip", "[protocol]") {
    const FrameHeader h = sample_header();
    const std::vector<std::uint8_t> bytes = encode_frame(h, kAu);
    REQUIRE(bytes.size() == kFrameHeaderSize + kAu.size());
    // The example of docs/protocol.md, byte by byte.
    const std::vector<std::uint8_t> expected_header = {
        'L',  'C',  'F',  '1',                          // magic
        36,   0,                                        // header_size
        3,    0,                                        // flags: key frame | pose time
        0x04, 0x03, 0x02, 0x01,                         // frame_number 0x01020304
        0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11, // server_time_us
        0,    0,    0,    0,    0,    0,    0xF8, 0x3F, // pose_time 1.5
        0x00, 0x10, 0,    0,                            // marked_texels 4096
        9,    0,    0,    0,                            // payload_size
    };
    CHECK(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 36) == expected_header);

    auto r = parse_frame(bytes);
    REQUIRE(std::holds_alternative<ParsedFrame>(r));
    const ParsedFrame& f = std::get<ParsedFrame>(r);
    CHECK(f.header == h);
    CHECK(std::vector<std::uint8_t>(f.payload.begin(), f.payload.end()) == kAu);
    CHECK(f.payload.data() == bytes.data() + 36);

    FrameHeader plain;  // no pose time, not key, 3-byte start code
    const std::vector<std::uint8_t> au3 = {0, 0, 1, 0x41, 0x9a};
    auto r2 = parse_frame(encode_frame(plain, au3));
    REQUIRE(std::holds_alternative<ParsedFrame>(r2));
    CHECK(std::get<ParsedFrame>(r2).header == plain);

    SECTION("a longer header from a later version is skipped") {
        std::vector<std::uint8_t> longer(bytes.begin(), bytes.begin() + 36);
        longer[4] = 40;
        longer.insert(longer.end(), {0xAA, 0xBB, 0xCC, 0xDD});
        longer.insert(longer.end(), kAu.begin(), kAu.end());
        longer[6] |= 0x80;  // unknown flag bits are ignored
        auto r3 = parse_frame(longer);
        REQUIRE(std::holds_alternative<ParsedFrame>(r3));
        CHECK(std::get<ParsedFrame>(r3).header == h);
        CHECK(std::vector<std::uint8_t>(std::get<ParsedFrame>(r3).payload.begin(),
                                        std::get<ParsedFrame>(r3).payload.end()) == kAu);
    }
    SECTION("pose_time is ignored without its flag") {
        std::vector<std::uint8_t> b = bytes;
        b[6] = 1;
        auto r4 = parse_frame(b);
        REQUIRE(std::holds_alternative<ParsedFrame>(r4));
        CHECK(std::get<ParsedFrame>(r4).header.pose_time == 0.0);
        CHECK_FALSE(std::get<ParsedFrame>(r4).header.has_pose_time);
    }
    SECTION("encode_frame refuses what parse_frame would reject") {
        CHECK_THROWS_AS(encode_frame(h, {}), std::invalid_argument);
        const std::vector<std::uint8_t> no_start = {1, 2, 3, 4};
        CHECK_THROWS_AS(encode_frame(h, no_start), std::invalid_argument);
        FrameHeader nan = h;
        nan.pose_time = std::nan("");
        CHECK_THROWS_AS(encode_frame(nan, kAu), std::invalid_argument);
        FrameHeader stray = plain;
        stray.pose_time = 2.0;
        CHECK_THROWS_AS(encode_frame(stray, kAu), std::invalid_argument);
    }
}

TEST_CASE("protocol: truncated and corrupt frames are named errors", "[protocol]") {
    const std::vector<std::uint8_t> good = encode_frame(sample_header(), kAu);
    CHECK(frame_err({}).message == "frame: 0 bytes, shorter than the 36-byte header");
    CHECK(frame_err(std::vector<std::uint8_t>(good.begin(), good.begin() + 35)).message ==
          "frame: 35 bytes, shorter than the 36-byte header");
    CHECK_THAT(frame_err(std::vector<std::uint8_t>(good.begin(), good.end() - 1)).message,
               Catch::StartsWith("frame: size mismatch: header_size 36 + payload_size 9 != 44"));
    std::vector<std::uint8_t> longer = good;
    longer.push_back(0);
    CHECK_THAT(frame_err(longer).message, Catch::StartsWith("frame: size mismatch"));

    std::vector<std::uint8_t> b = good;
    b[3] = '2';
    CHECK(frame_err(b).message == "frame: bad magic (expected \"LCF1\")");
    b = good;
    b[4] = 20;
    CHECK(frame_err(b).message == "frame: header_size 20 < 36");
    b = good;
    b[32] = 0;  // payload_size 0, header only
    b.resize(36);
    CHECK(frame_err(b).message == "frame: empty payload");
    b = good;
    b[36 + 2] = 7;  // breaks 00 00 00 01
    CHECK(frame_err(b).message == "frame: payload is not an Annex-B access unit (no start code)");
    b = good;
    const double inf = HUGE_VAL;
    std::memcpy(b.data() + 20, &inf, 8);
    CHECK(frame_err(b).message == "frame: pose_time is not finite");
    b = good;
    b[32] = 0xFF;
    b[35] = 0xFF;  // payload_size near 4 GiB: no overflow, a mismatch
    CHECK_THAT(frame_err(b).message, Catch::StartsWith("frame: size mismatch"));
    CHECK(frame_err(b).code == kBadMessage);
}

TEST_CASE("protocol: deterministic fuzz never crashes or throws", "[protocol][fuzz]") {
    std::mt19937_64 rng(0x1c0ffee);  // fixed seed: the same inputs on every run
    auto below = [&](std::size_t n) { return static_cast<std::size_t>(rng() % n); };

    std::vector<std::string> texts = {
        to_json(sample_camera()),
        to_json(LightEdit{"tok", LightRemove{1}}),
        R"({"type":"light","token":"t","op":"add","kind":"spot","position":[0,1,0],"direction":[0,-1,0],)"
        R"("color":[1,1,1],"intensity":3,"inner_cone_deg":10,"outer_cone_deg":20})",
        to_json(ClientStats{60, 10, 1, 3.5, json{{"a", {1, 2}}}}),
        to_json(Ping{3, 4.5}),
        to_json(Pong{3, 4.5, 6.0}),
        to_json(make_hello(64)),
    };
    const std::vector<std::uint8_t> frame = encode_frame(sample_header(), kAu);
    const std::string alphabet = "{}[]\",:0123456789.eE+-truefalsnl \\u\"type\"";

    std::size_t ok_client = 0, ok_frames = 0;
    auto feed = [&](const std::string& s) {
        std::variant<ClientMessage, ParseError> r;
        REQUIRE_NOTHROW(r = parse_client_message(s, 4096));
        ok_client += std::holds_alternative<ClientMessage>(r);
        REQUIRE_NOTHROW((void)parse_server_message(s, 4096));
        const std::vector<std::uint8_t> bytes(s.begin(), s.end());
        std::variant<ParsedFrame, ParseError> f;
        REQUIRE_NOTHROW(f = parse_frame(bytes));
        if (const auto* p = std::get_if<ParsedFrame>(&f)) {
            ++ok_frames;
            REQUIRE(p->payload.data() + p->payload.size() == bytes.data() + bytes.size());
        }
    };
    for (int i = 0; i < 20000; ++i) {
        std::string s;
        switch (i % 4) {
        case 0: {  // random bytes
            s.resize(below(200));
            for (char& c : s) c = static_cast<char>(rng());
            break;
        }
        case 1: {  // random JSON-ish tokens
            s.resize(below(200));
            for (char& c : s) c = alphabet[below(alphabet.size())];
            break;
        }
        case 2: {  // mutated valid text message
            s = texts[below(texts.size())];
            const std::size_t edits = 1 + below(4);
            for (std::size_t k = 0; k < edits && !s.empty(); ++k) {
                const std::size_t at = below(s.size());
                switch (below(4)) {
                case 0: s[at] = static_cast<char>(rng()); break;
                case 1: s[at] = alphabet[below(alphabet.size())]; break;
                case 2: s.erase(at, 1 + below(8)); break;
                default: s.insert(at, s.substr(below(s.size()), below(16))); break;
                }
            }
            break;
        }
        default: {  // mutated valid frame
            std::vector<std::uint8_t> b = frame;
            const std::size_t edits = 1 + below(3);
            for (std::size_t k = 0; k < edits; ++k) {
                switch (below(3)) {
                case 0: b[below(b.size())] = static_cast<std::uint8_t>(rng()); break;
                case 1: b.resize(below(b.size() + 1)); if (b.empty()) b.push_back(0); break;
                default: b.push_back(static_cast<std::uint8_t>(rng())); break;
                }
            }
            s.assign(b.begin(), b.end());
            break;
        }
        }
        feed(s);
    }
    // The mutations keep some inputs valid, so the accepting paths ran too.
    INFO("valid client messages " << ok_client << ", valid frames " << ok_frames);
    CHECK(ok_client > 0);
    CHECK(ok_frames > 0);
}

TEST_CASE("protocol: tokens match only when equal and non-empty", "[protocol][auth]") {
    CHECK(tokens_match("s3cret", "s3cret"));
    CHECK_FALSE(tokens_match("s3creT", "s3cret"));
    CHECK_FALSE(tokens_match("s3cre", "s3cret"));      // a prefix
    CHECK_FALSE(tokens_match("s3cretX", "s3cret"));    // longer
    CHECK_FALSE(tokens_match("", "s3cret"));
    CHECK_FALSE(tokens_match("", ""));                 // no token configured: nothing matches
    CHECK_FALSE(tokens_match(std::string("s3c\0et", 6), "s3cret"));
}
