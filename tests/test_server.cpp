// The render server end to end: a real server on a free 127.0.0.1 port, real
// WebSocket clients (tests/ws_test_client.h), frames decoded with libavcodec.
#include "apps/common/render_server.h"
#include "engine/atlas.h"
#include "engine/fault_injection.h"
#include "engine/scene_loader.h"
#include "tests/gl_fixture.h"
#include "tests/h264_decoder.h"
#include "tests/image_compare.h"
#include "tests/temp_dir.h"
#include "streaming/ws_client.h"

#include <catch2/catch.hpp>

#include <cctype>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

using namespace lc;
using lc::WsMessage;
using WsTestClient = lc::WsClient;
using lc::test::psnr_rgb8;

namespace {

struct ServerFixture {
    test::TempDir dir;
    Scene scene;
    std::unique_ptr<RenderServer> server;

    explicit ServerFixture(const std::string& token = "secret", int max_clients = 64,
                           const std::function<void(RenderServerOptions&)>& tweak = {}) {
        test::gl_context();
        scene = load_scene("builtin:cornell");
        AtlasOptions atlas;
        atlas.resolution = 64;
        atlas_scene(scene, atlas);
        RenderServerOptions o;
        o.bake.lightmap = 64;
        o.bake.voxels = 32;
        o.fill_rows_per_frame = 32;
        o.fps = 200.0;   // frames as fast as the tests pump
        o.token = token;
        o.network.port = 0;
        o.network.web_root = dir.path();
        o.network.scene_root = dir / "scene";
        o.network.max_clients = max_clients;
        o.network.max_message_bytes = 4096;
        if (tweak) tweak(o);
        server = std::make_unique<RenderServer>(scene, o);
    }
    auto pump() { return [this] { server->step(1); }; }
};

proto::Hello expect_hello(WsTestClient& c, ServerFixture& f) {
    const auto m = c.receive(f.pump());
    REQUIRE(m);
    REQUIRE(m->opcode == 1);
    auto parsed = proto::parse_server_message(m->text());
    REQUIRE(std::holds_alternative<proto::ServerMessage>(parsed));
    const auto& msg = std::get<proto::ServerMessage>(parsed);
    REQUIRE(std::holds_alternative<proto::Hello>(msg));
    return std::get<proto::Hello>(msg);
}

// The next binary frame, parsed (text messages in between are returned in `texts`).
std::optional<std::pair<proto::FrameHeader, std::vector<std::uint8_t>>> next_frame(
    WsTestClient& c, ServerFixture& f, std::vector<std::string>* texts = nullptr, int timeout_ms = 5000) {
    while (auto m = c.receive(f.pump(), timeout_ms)) {
        if (m->opcode == 1) {
            if (texts) texts->push_back(m->text());
            continue;
        }
        if (m->opcode != 2) {
            INFO("message with opcode " << m->opcode << ", close code " << m->close_code() << ": " << m->text().substr(2));
            CHECK(m->opcode == 2);
            return std::nullopt;
        }
        auto parsed = proto::parse_frame(m->data);
        REQUIRE(std::holds_alternative<proto::ParsedFrame>(parsed));
        const auto& frame = std::get<proto::ParsedFrame>(parsed);
        return std::make_pair(frame.header, std::vector<std::uint8_t>(frame.payload.begin(), frame.payload.end()));
    }
    return std::nullopt;
}

std::string camera_json(double t, glm::vec3 eye) {
    proto::CameraMsg m;
    m.position = glm::dvec3(eye);
    const CameraPose p = pose_looking_at(t, eye, {0, 1, 0}, glm::radians(40.0f), 1.33f);
    m.orientation = glm::dquat(p.orientation);
    m.fov_y_deg = 40.0;
    m.aspect = 1.33;
    m.time = t;
    m.frame_interval = 1.0 / 30.0;
    return proto::to_json(m);
}

// Reads text messages (skipping frames and other texts) until one has `type`.
std::optional<std::string> next_text_of_type(WsTestClient& c, ServerFixture& f, const std::string& type) {
    const std::string needle = "\"type\":\"" + type + "\"";
    while (auto m = c.receive(f.pump())) {
        if (m->opcode == 1 && m->text().find(needle) != std::string::npos) return m->text();
        if (m->opcode == 8) return std::nullopt;
    }
    return std::nullopt;
}

// Of the A texels (right half) where two expected frames differ clearly,
// the share where `decoded` is closer to `own` than to `other`.
double share_closer_to_own(const ByteImage& decoded, const ByteImage& own, const ByteImage& other, std::size_t* count) {
    std::size_t n = 0, closer = 0;
    for (int y = 0; y < own.height; ++y)
        for (int x = own.width / 2; x < own.width; ++x) {
            const std::size_t i = (static_cast<std::size_t>(y) * own.width + x) * 4;
            if (std::abs(int(own.rgba[i]) - int(other.rgba[i])) < 16) continue;
            ++n;
            closer += std::abs(int(decoded.rgba[i]) - int(own.rgba[i])) < std::abs(int(decoded.rgba[i]) - int(other.rgba[i]));
        }
    *count = n;
    return n ? double(closer) / double(n) : 0.0;
}

// Two clients' streams decoded until neither gets a frame for 600 ms.
struct TwoStreams {
    ByteImage last_a, last_b;   // the last picture each decoded
    int frames_a = 0, frames_b = 0;
};
TwoStreams decode_until_quiet(WsTestClient& a, WsTestClient& b, ServerFixture& f) {
    TwoStreams r;
    test::Decoder dec_a, dec_b;
    for (bool any = true; any;) {
        any = false;
        for (auto [c, dec, last, n] : {std::tuple{&a, &dec_a, &r.last_a, &r.frames_a}, std::tuple{&b, &dec_b, &r.last_b, &r.frames_b}}) {
            if (auto frame = next_frame(*c, f, nullptr, 600)) {
                REQUIRE(dec->decode(frame->second, *last));
                ++*n;
                any = true;
            }
        }
    }
    return r;
}

}  // namespace

TEST_CASE("a client gets hello and a key frame that decodes to the lightmap", "[server]") {
    ServerFixture f;
    WsTestClient c(f.server->port(), f.pump());
    const proto::Hello hello = expect_hello(c, f);
    CHECK(hello.lightmap_size == 64);
    CHECK(hello.frame_width == 128);
    CHECK(hello.scene_url == "/scene/scene.gltf");
    CHECK(hello.codec == f.server->codec_string());
    const auto frame = next_frame(c, f);
    REQUIRE(frame);
    CHECK(frame->first.key_frame);
    test::Decoder decoder;
    ByteImage decoded;
    REQUIRE(decoder.decode(frame->second, decoded));
    const ByteImage expected = pack_lightmap(f.server->client_lightmap(int(hello.client_id)), f.server->options().curve);
    const double p = psnr_rgb8(decoded, expected);
    std::cout << "key frame " << frame->second.size() << " bytes, PSNR against the lightmap " << p << " dB\n";
    CHECK(p > 30.0);   // an atlas with hard chart edges in 4:2:0 (docs/codec.md)

    // The scene and the status are served on the same port.
    const auto [status, body] = http_get(f.server->port(), "/status", f.pump());
    CHECK(status == 200);
    CHECK(nlohmann::json::parse(body)["clients"] == 1);
    CHECK(http_get(f.server->port(), "/scene/scene.gltf", f.pump()).first == 200);
    CHECK(http_get(f.server->port(), "/scene/../../etc/passwd", f.pump()).first == 404);
    CHECK(http_get(f.server->port(), "/no-such-file.js", f.pump()).first == 404);
}

TEST_CASE("the server answers /healthz and /metrics in the Prometheus text format", "[server]") {
    ServerFixture f;
    WsTestClient c(f.server->port(), f.pump());
    expect_hello(c, f);
    REQUIRE(next_frame(c, f));   // the key frame: at least one frame sent
    const auto [health, health_body] = http_get(f.server->port(), "/healthz", f.pump());
    CHECK(health == 200);
    CHECK(health_body == "ok\n");
    const auto [status, body] = http_get(f.server->port(), "/metrics", f.pump());
    REQUIRE(status == 200);
    // Every sample line: name{labels} value; the families we promise are there.
    std::map<std::string, double> samples;
    std::istringstream lines(body);
    for (std::string line; std::getline(lines, line);) {
        if (line.empty() || line[0] == '#') continue;
        const auto space = line.rfind(' ');
        REQUIRE(space != std::string::npos);
        samples[line.substr(0, space)] = std::stod(line.substr(space + 1));
    }
    CHECK(samples.at("lightcast_clients") == 1);
    CHECK(samples.at("lightcast_frames_sent_total") >= 1);
    CHECK(samples.at("lightcast_bytes_sent_total") > 0);
    CHECK(samples.at("lightcast_frames_computed_total") >= 1);
    CHECK(samples.count("lightcast_marked_texels") == 1);
    CHECK(samples.at("lightcast_refine_enabled") == 0);
    const double count = samples.at("lightcast_frame_duration_milliseconds_count");
    CHECK(count >= 1);
    CHECK(samples.at("lightcast_frame_duration_milliseconds_bucket{le=\"+Inf\"}") == count);
    CHECK(samples.at("lightcast_frame_duration_milliseconds_bucket{le=\"1\"}") <=
          samples.at("lightcast_frame_duration_milliseconds_bucket{le=\"5000\"}"));
    CHECK(body.find("# TYPE lightcast_frames_sent_total counter") != std::string::npos);
    CHECK(body.find("# TYPE lightcast_frame_duration_milliseconds histogram") != std::string::npos);
    CHECK(body.find("lightcast_info{scene=\"builtin:cornell\"") != std::string::npos);
}

TEST_CASE("camera messages make frames follow", "[server]") {
    ServerFixture f;
    WsTestClient c(f.server->port(), f.pump());
    expect_hello(c, f);
    REQUIRE(next_frame(c, f));   // the key frame
    for (int i = 0; i < 3; ++i) c.send_text(camera_json(0.1 * (i + 1), {-0.3f + 0.2f * i, 1.0f, 3.5f}));
    const auto frame = next_frame(c, f);
    REQUIRE(frame);
    CHECK_FALSE(frame->first.key_frame);
    CHECK(frame->first.has_pose_time);
    CHECK(frame->first.marked_texels > 0);
}

TEST_CASE("a client re-sending an unchanged pose moves nothing: no marking, no frame", "[server]") {
    // Some clients send their pose every frame, moving or not. Only a change
    // of the views to mark is a camera move (view mode: a specular re-trace
    // of everything in view and a frame).
    ServerFixture f;
    WsTestClient c(f.server->port(), f.pump());
    expect_hello(c, f);
    const glm::vec3 eye{-0.3f, 1.0f, 3.5f};
    c.send_text(camera_json(0.1, eye));
    while (next_frame(c, f, nullptr, 600)) {}   // the key frame and the first view's specular part
    const std::uint64_t encoded = f.server->frames_encoded();
    int moved = 0;
    for (int i = 0; i < 8; ++i) {
        c.send_text(camera_json(0.2 + 0.1 * i, eye));
        for (int k = 0; k < 5; ++k) f.server->service(10);   // the server reads it
        f.server->frame();
        moved += f.server->last_frame().strategy != Strategy::Idle;
    }
    CHECK(moved == 0);
    CHECK(f.server->frames_encoded() == encoded);
    c.send_text(camera_json(1.1, eye + glm::vec3(0.2f, 0.0f, 0.0f)));   // now it moves
    for (int k = 0; k < 5; ++k) f.server->service(10);
    f.server->frame();
    CHECK(f.server->last_frame().strategy == Strategy::CameraOnly);
    CHECK(f.server->last_frame().marked > 0);
    CHECK(f.server->frames_encoded() > encoded);
}

TEST_CASE("light edits need the token and then change the lightmap", "[server]") {
    ServerFixture f("open-sesame");
    WsTestClient c(f.server->port(), f.pump());
    expect_hello(c, f);
    REQUIRE(next_frame(c, f));
    const FloatImage before = f.server->lightmap();
    c.send_text(R"({"type":"light","token":"wrong","op":"change","index":0,"intensity":20})");
    std::vector<std::string> texts;
    // An error comes back and nothing changes.
    auto error = next_text_of_type(c, f, "error");
    REQUIRE(error);
    CHECK(error->find("unauthorized") != std::string::npos);
    CHECK(f.server->lights()[0].intensity != 20.0f);
    c.send_text(R"({"type":"light","token":"open-sesame","op":"change","index":0,"intensity":20})");
    // Every client hears the new light list (it draws direct light itself).
    const auto lights = next_text_of_type(c, f, "lights");
    REQUIRE(lights);
    auto parsed = proto::parse_server_message(*lights);
    REQUIRE(std::holds_alternative<proto::ServerMessage>(parsed));
    const auto& list = std::get<proto::LightsMsg>(std::get<proto::ServerMessage>(parsed)).lights;
    REQUIRE(list.size() == f.scene.lights.size());
    CHECK(list[0].intensity == Approx(20.0));
    const auto frame = next_frame(c, f, &texts);
    REQUIRE(frame);
    const FloatImage after = f.server->lightmap();
    double change = 0.0;
    for (std::size_t i = 0; i < after.rgba.size(); ++i) change = std::max(change, double(std::abs(after.rgba[i] - before.rgba[i])));
    std::cout << "largest lightmap change after the light edit: " << change << "\n";
    CHECK(change > 1e-3);
    c.send_text(R"({"type":"light","token":"open-sesame","op":"remove","index":7})");
    error = next_text_of_type(c, f, "error");
    REQUIRE(error);
    CHECK(error->find("bad_light") != std::string::npos);
}

TEST_CASE("each client's stream carries the specular part of its own view", "[server]") {
    ServerFixture f;
    WsTestClient a(f.server->port(), f.pump()), b(f.server->port(), f.pump());
    const int id_a = int(expect_hello(a, f).client_id), id_b = int(expect_hello(b, f).client_id);
    a.send_text(camera_json(0.1, {-0.8f, 1.2f, 3.0f}));
    b.send_text(camera_json(0.1, {0.8f, 0.4f, 3.0f}));
    // Decode both streams until they fall quiet (the camera is still: the
    // fill finishes and frames stop).
    const auto [last_a, last_b, frames_a, frames_b] = decode_until_quiet(a, b, f);
    REQUIRE(frames_a >= 2);
    REQUIRE(frames_b >= 2);
    const FloatImage lm_a = f.server->client_lightmap(id_a), lm_b = f.server->client_lightmap(id_b);
    double rgb_diff = 0.0, a_diff = 0.0;
    for (std::size_t i = 0; i < lm_a.rgba.size(); ++i) {
        const double d = std::abs(lm_a.rgba[i] - lm_b.rgba[i]);
        if (i % 4 == 3) a_diff = std::max(a_diff, d);
        else rgb_diff = std::max(rgb_diff, d);
    }
    std::cout << "per-client specular: largest A difference between two views " << a_diff << ", RGB " << rgb_diff << "\n";
    CHECK(rgb_diff == 0.0);   // diffuse light is shared
    CHECK(a_diff > 0.01);     // specular light is not
    // Each client decoded its own lightmap, not the other's.
    const ByteImage own_a = pack_lightmap(lm_a, f.server->options().curve), own_b = pack_lightmap(lm_b, f.server->options().curve);
    std::size_t n_a = 0, n_b = 0;
    const double share_a = share_closer_to_own(last_a, own_a, own_b, &n_a);
    const double share_b = share_closer_to_own(last_b, own_b, own_a, &n_b);
    std::cout << "of " << n_a << " specular texels that differ between the views, client A's stream is closer to its own view at "
              << 100.0 * share_a << " %, client B's at " << 100.0 * share_b << " %\n";
    CHECK(n_a > 20);
    CHECK(share_a > 0.9);
    CHECK(share_b > 0.9);
}

TEST_CASE("directional specular: one stream for every client, and a camera-only frame sends no lightmap bytes",
          "[server][directional]") {
    ServerFixture f("secret", 64, [](RenderServerOptions& o) { o.bake.specular = SpecularMode::Directional; });
    CHECK_FALSE(f.server->options().per_client_specular);   // nothing depends on the eye
    WsTestClient a(f.server->port(), f.pump()), b(f.server->port(), f.pump());
    const proto::Hello hello = expect_hello(a, f);
    expect_hello(b, f);
    CHECK(hello.frame_layout == proto::kLayoutDirectional);
    CHECK(hello.frame_width == 2 * hello.lightmap_size);
    CHECK(hello.frame_height == hello.lightmap_size);   // RGB | u: the same size as the view layout
    a.send_text(camera_json(0.1, {-0.8f, 1.2f, 3.0f}));
    b.send_text(camera_json(0.1, {0.8f, 0.4f, 3.0f}));
    // Both decode until the stream falls quiet (the fill ends).
    const auto [last_a, last_b, frames_a, frames_b] = decode_until_quiet(a, b, f);
    REQUIRE(frames_a >= 1);
    REQUIRE(frames_b >= 1);
    REQUIRE(last_a.width == int(hello.frame_width));
    REQUIRE(last_a.height == int(hello.frame_height));
    CHECK(psnr_rgb8(last_a, last_b) == std::numeric_limits<double>::infinity());   // one broadcast stream: bit-identical pictures
    // What they decoded is the lightmap and its gradient within codec loss:
    // the RGB half as in the view layout, the gradient at the atlas' texels
    // within a few of its 8-bit steps (4:2:0 chroma carries two of its axes).
    const FloatImage sent_direction = f.server->direction();
    const ByteImage expected = pack_lightmap(f.server->lightmap(), f.server->options().curve, &sent_direction);
    auto left_half = [](const ByteImage& img) {
        ByteImage half{img.width / 2, img.height, {}};
        for (int y = 0; y < img.height; ++y) {
            const auto row = img.rgba.begin() + std::ptrdiff_t(y) * img.width * 4;
            half.rgba.insert(half.rgba.end(), row, row + std::ptrdiff_t(half.width) * 4);
        }
        return half;
    };
    const double p = psnr_rgb8(left_half(last_a), left_half(expected));
    FloatImage direction;
    const FloatImage decoded = unpack_lightmap(last_a, f.server->options().curve, &direction);
    // A is not sent: the decoded A is the luminance of the decoded RGB, which
    // is what the server's own A holds (the clients anchor the model there).
    for (std::size_t i = 0; i < decoded.rgba.size(); i += 4)
        REQUIRE(decoded.rgba[i + 3] == Approx(0.2126f * decoded.rgba[i] + 0.7152f * decoded.rgba[i + 1] +
                                              0.0722f * decoded.rgba[i + 2]).margin(1e-6));
    const FloatImage served = f.server->lightmap();
    for (std::size_t i = 0; i < served.rgba.size(); i += 4)
        REQUIRE(served.rgba[i + 3] == Approx(0.2126f * served.rgba[i] + 0.7152f * served.rgba[i + 1] +
                                             0.0722f * served.rgba[i + 2]).epsilon(2e-3).margin(1e-6));
    REQUIRE(direction.width == int(hello.lightmap_size));
    const int n = int(hello.lightmap_size);
    std::vector<float> pos(std::size_t(n) * n * 4);
    glGetTextureImage(f.server->baker().tsg().position(), 0, GL_RGBA, GL_FLOAT, GLsizei(pos.size() * sizeof(float)), pos.data());
    // Against the loss of 4:2:0 alone (two of u's axes ride on chroma).
    const Yuv420 yuv = rgb_to_yuv420(expected);
    FloatImage subsampled;
    unpack_lightmap(yuv420_to_rgb(yuv.y.data(), yuv.width, yuv.u.data(), yuv.width / 2, yuv.v.data(), yuv.width / 2,
                                  yuv.width, yuv.height),
                    f.server->options().curve, &subsampled);
    double err = 0.0, err_420 = 0.0, size = 0.0;
    std::size_t texels = 0;
    for (std::size_t i = 0; i < pos.size(); i += 4) {
        if (pos[i + 3] <= 0.0f) continue;
        for (int c = 0; c < 3; ++c) {
            err += std::abs(direction.rgba[i + c] - sent_direction.rgba[i + c]);
            err_420 += std::abs(subsampled.rgba[i + c] - sent_direction.rgba[i + c]);
            size += std::abs(sent_direction.rgba[i + c]);
        }
        ++texels;
    }
    const double step = kDirectionRange / 127.0, per = 1.0 / (3.0 * texels);
    std::cout << "directional stream: " << frames_a << " frames; PSNR of the RGB half " << p << " dB; gradient: mean |u| "
              << size * per << ", decoded within " << err * per << " (4:2:0 alone " << err_420 * per << ")\n";
    CHECK(p > 30.0);
    CHECK(err < 0.5 * size);
    CHECK(err < 1.5 * err_420 + 2.0 * step / per);

    // Only the cameras move now: nothing is stale, so nothing is computed or sent.
    const std::uint64_t encoded = f.server->frames_encoded();
    const FloatImage before = f.server->lightmap();
    int camera_frames = 0;
    for (int i = 0; i < 6; ++i) {
        a.send_text(camera_json(0.2 + 0.1 * i, {-0.8f + 0.1f * i, 1.2f, 3.0f}));
        b.send_text(camera_json(0.2 + 0.1 * i, {0.8f, 0.4f + 0.1f * i, 2.8f}));
        for (int k = 0; k < 20; ++k) {
            f.server->step(1);
            if (f.server->last_frame().strategy != Strategy::CameraOnly) continue;
            ++camera_frames;
            CHECK(f.server->last_frame().marked == 0);
        }
    }
    CHECK(camera_frames >= 6);
    CHECK(f.server->frames_encoded() == encoded);
    CHECK(!next_frame(a, f, nullptr, 300));
    CHECK(!next_frame(b, f, nullptr, 300));
    CHECK(f.server->lightmap().rgba == before.rgba);
}

TEST_CASE("a lightmap too large for one H.264 frame is refused before the bake, naming the limit", "[server][directional]") {
    const auto make = [](int lightmap, SpecularMode mode) {
        ServerFixture f("secret", 64, [&](RenderServerOptions& o) {
            o.bake.lightmap = lightmap;
            o.bake.specular = mode;
        });
    };
    // Both layouts are 2N x N.
    CHECK_THROWS_WITH(make(4096, SpecularMode::Directional), Catch::Contains("8192x4096") && Catch::Contains("at most 2048"));
    CHECK_THROWS_WITH(make(4096, SpecularMode::View), Catch::Contains("8192x4096"));
}

TEST_CASE("a light moved in process (the studio with --serve) reaches connected clients", "[server]") {
    ServerFixture f;
    WsTestClient c(f.server->port(), f.pump());
    expect_hello(c, f);
    test::Decoder decoder;
    ByteImage before, after;
    // Everything up to the quiet point: the key frame and the first fill.
    while (auto frame = next_frame(c, f, nullptr, 600)) REQUIRE(decoder.decode(frame->second, before));
    std::vector<Light> lights = f.server->lights();
    REQUIRE_FALSE(lights.empty());
    lights[0].intensity *= 4.0f;
    lights[0].position.x += 0.4f;
    f.server->set_lights(lights);   // what the studio's Scene panel does
    const auto text = next_text_of_type(c, f, "lights");
    REQUIRE(text);
    auto parsed = proto::parse_server_message(*text);
    REQUIRE(std::holds_alternative<proto::ServerMessage>(parsed));
    const auto& list = std::get<proto::LightsMsg>(std::get<proto::ServerMessage>(parsed)).lights;
    CHECK(list.at(0).intensity == Approx(lights[0].intensity));
    CHECK(list.at(0).position.x == Approx(lights[0].position.x));
    int frames = 0;
    while (auto frame = next_frame(c, f, nullptr, 600)) {
        REQUIRE(decoder.decode(frame->second, after));
        ++frames;
    }
    REQUIRE(frames > 0);
    double mean_before = 0.0, mean_after = 0.0;
    for (std::size_t i = 0; i < before.rgba.size(); i += 4) {
        mean_before += before.rgba[i + 1];
        mean_after += after.rgba[i + 1];
    }
    std::cout << "client frames after the in-process light edit: " << frames << ", mean decoded G " << mean_before / (before.rgba.size() / 4)
              << " -> " << mean_after / (after.rgba.size() / 4) << "\n";
    CHECK(mean_after > mean_before * 1.1);   // four times the light: a brighter lightmap in the client's stream
}

TEST_CASE("while a light change settles, texels in view stream at once and the rest once, settled", "[server][hold]") {
    // Three bounces: the light change traces what the camera sees, the fill
    // the rest, then two fed-back bounces change every texel twice more.
    // Holds: none; out of view; out of view and, in view, the fed-back bounces.
    for (int mode : {1, 0, 2}) {
        const bool hold = mode >= 1, hold_bounces = mode == 2;
        CAPTURE(mode);
        ServerFixture f("secret", 64, [&](RenderServerOptions& o) {
            o.bake.specular = SpecularMode::Directional;
            o.bake.bounces = 3;
            o.hold_out_of_view = hold;
            o.hold_bounces = hold_bounces;
        });
        WsTestClient c(f.server->port(), f.pump());
        const proto::Hello hello = expect_hello(c, f);
        const int id = int(hello.client_id);
        c.send_text(camera_json(0.1, {0.0f, 1.0f, 1.2f}));   // near the back wall: much is out of view
        while (next_frame(c, f, nullptr, 600)) {}             // the key frame and the first fill
        REQUIRE_FALSE(f.server->holding_out_of_view());
        const FloatImage sent_before = f.server->client_lightmap(id);

        std::vector<Light> lights = f.server->lights();
        lights[0].intensity *= 3.0f;
        lights[0].position.x += 0.4f;
        f.server->set_lights(lights);
        const int n = int(hello.lightmap_size);
        std::vector<float> pos(std::size_t(n) * n * 4);
        glGetTextureImage(f.server->baker().tsg().position(), 0, GL_RGBA, GL_FLOAT, GLsizei(pos.size() * sizeof(float)), pos.data());
        std::vector<std::uint8_t> buried(std::size_t(n) * n);
        glPixelStorei(GL_PACK_ALIGNMENT, 1);
        glGetTextureImage(f.server->baker().buried(), 0, GL_RED, GL_UNSIGNED_BYTE, GLsizei(buried.size()), buried.data());
        // A texel of its own (not padding, not buried): what the hold moves.
        auto own = [&](std::size_t t) { return pos[t * 4 + 3] > 0.0f && buried[t] == 0; };
        auto same = [](const FloatImage& a, const FloatImage& b, std::size_t t) {
            for (int k = 0; k < 4; ++k)
                if (a.rgba[t * 4 + k] != b.rgba[t * 4 + k]) return false;
            return true;
        };
        std::vector<int> values_out_of_view(std::size_t(n) * n, 1);   // distinct values each texel streamed
        std::vector<int> values_in_view(std::size_t(n) * n, 1);
        FloatImage last_sent = sent_before, sent_first;
        std::vector<std::uint8_t> in_view;
        int frames = 0, held_frames = 0;
        std::size_t in_view_count = 0, out_of_view_count = 0;
        do {
            f.server->service(0);
            f.server->frame();
            ++frames;
            const FloatImage sent = f.server->client_lightmap(id), computed = f.server->lightmap();
            if (frames == 1) {
                in_view = f.server->baker().marker().read_in_view();
                for (std::size_t t = 0; t < in_view.size(); ++t)
                    if (own(t)) ++(in_view[t] ? in_view_count : out_of_view_count);
            }
            held_frames += f.server->holding_out_of_view();
            if (frames == 1) sent_first = sent;
            std::size_t in_view_behind = 0, in_view_moved = 0, out_of_view_moved = 0;
            for (std::size_t t = 0; t < in_view.size(); ++t) {
                if (!own(t)) continue;
                if (in_view[t] && !same(sent, computed, t)) ++in_view_behind;
                if (in_view[t] && f.server->holding_out_of_view() && !same(sent, sent_first, t)) ++in_view_moved;
                if (in_view[t] && !same(sent, last_sent, t)) ++values_in_view[t];
                if (!in_view[t] && !same(sent, last_sent, t)) ++values_out_of_view[t];
                if (!in_view[t] && f.server->holding_out_of_view() && !same(sent, sent_before, t)) ++out_of_view_moved;
            }
            if (!hold_bounces || frames == 1)
                CHECK(in_view_behind == 0);  // what the camera sees is sent as computed, every frame
            else
                CHECK(in_view_moved == 0);   // or, holding the bounces, its first bounce until it settles
            CHECK(out_of_view_moved == 0);   // while holding, the rest is what the client had
            last_sent = sent;
        } while (f.server->light_settling() && frames < 200);
        REQUIRE(frames < 200);
        CHECK_FALSE(f.server->holding_out_of_view());
        const FloatImage settled = f.server->lightmap(), sent = f.server->client_lightmap(id);
        std::size_t sent_once = 0, sent_more = 0, mismatched = 0, in_view_more = 0;
        for (std::size_t t = 0; t < in_view.size(); ++t) {
            if (!own(t)) continue;
            mismatched += !same(sent, settled, t);
            in_view_more += in_view[t] && values_in_view[t] > 3;   // before, the first bounce and the settled value
            if (in_view[t]) continue;
            sent_once += values_out_of_view[t] == 2;
            sent_more += values_out_of_view[t] > 2;
        }
        std::cout << "light change, hold " << (hold_bounces ? "out of view and bounces" : hold ? "out of view" : "off") << ": " << in_view_count << " texels in view, "
                  << out_of_view_count << " out of view; " << frames << " frames to settle (" << held_frames
                  << " holding); out of view streamed once " << sent_once << ", more often " << sent_more
                  << "; in view streamed more than twice " << in_view_more << "\n";
        REQUIRE(in_view_count > 0);
        REQUIRE(out_of_view_count > in_view_count / 10);
        CHECK(mismatched == 0);   // settled, the client has the whole lightmap
        if (hold) {
            CHECK(held_frames == frames - 1);   // every frame but the one that settles it
            CHECK(sent_more == 0);
            CHECK(sent_once > out_of_view_count / 2);
            if (hold_bounces) CHECK(in_view_more == 0);
            else CHECK(in_view_more > in_view_count / 2);   // each fed-back bounce re-sent them
        } else {
            CHECK(held_frames == 0);
            CHECK(sent_more > out_of_view_count / 2);   // each bounce sent them again
        }
    }
}

TEST_CASE("garbage, truncated and huge messages leave the server serving others", "[server][bad-input]") {
    ServerFixture f;
    WsTestClient good(f.server->port(), f.pump());
    expect_hello(good, f);
    REQUIRE(next_frame(good, f));

    {   // not JSON, wrong types, unknown type: error replies, connection kept
        WsTestClient bad(f.server->port(), f.pump());
        expect_hello(bad, f);
        bad.send_text("this is not json");
        bad.send_text(R"({"type":"camera","position":[1,2]})");
        bad.send_text(R"({"type":"teleport"})");
        int errors = 0;
        std::vector<std::string> texts;
        while (errors < 3) {
            auto m = bad.receive(f.pump(), 3000);
            REQUIRE(m);
            if (m->opcode == 1 && m->text().find("\"error\"") != std::string::npos) ++errors;
        }
        CHECK_FALSE(bad.closed());
    }
    {   // oversized: closed with 1009
        WsTestClient huge(f.server->port(), f.pump());
        expect_hello(huge, f);
        const std::string big(100000, 'x');
        huge.send_text(big);
        std::optional<WsMessage> m;
        while ((m = huge.receive(f.pump(), 3000)) && m->opcode != 8) {}
        REQUIRE(m);
        CHECK(m->close_code() == 1009);
    }
    {   // a truncated frame header and then a vanishing socket
        WsTestClient cut(f.server->port(), f.pump());
        expect_hello(cut, f);
        const unsigned char partial[] = {0x81, 0xfe, 0x10};   // text, masked, 16-bit length, then nothing
        cut.send_raw(partial, sizeof(partial));
        cut.close_socket();
    }
    {   // binary from a client: closed with 1003
        WsTestClient bin(f.server->port(), f.pump());
        expect_hello(bin, f);
        const unsigned char bytes[] = {1, 2, 3};
        bin.send_frame(2, bytes, sizeof(bytes));
        std::optional<WsMessage> m;
        while ((m = bin.receive(f.pump(), 3000)) && m->opcode != 8) {}
        REQUIRE(m);
        CHECK(m->close_code() == 1003);
    }
    for (int i = 0; i < 50; ++i) f.server->step(2);
    CHECK(f.server->clients() == 1);
    // The good client is still served.
    good.send_text(camera_json(1.0, {0.2f, 1.1f, 3.3f}));
    good.send_text(camera_json(1.1, {0.3f, 1.1f, 3.3f}));
    // Key frames made for the clients that joined may still be queued first.
    std::uint32_t marked = 0;
    for (int i = 0; i < 10 && marked == 0; ++i) {
        const auto frame = next_frame(good, f);
        REQUIRE(frame);
        marked = frame->first.marked_texels;
    }
    CHECK(marked > 0);
}

TEST_CASE("16 clients at once all receive key frames", "[server]") {
    ServerFixture f;
    std::vector<std::unique_ptr<WsTestClient>> clients;
    for (int i = 0; i < 16; ++i) clients.push_back(std::make_unique<WsTestClient>(f.server->port(), f.pump()));
    CHECK(f.server->clients() == 16);
    int keys = 0;
    for (auto& c : clients) {
        expect_hello(*c, f);
        const auto frame = next_frame(*c, f);
        REQUIRE(frame);
        keys += frame->first.key_frame;
    }
    CHECK(keys == 16);
    // One leaves mid-stream; the server cleans it up and carries on.
    clients[3]->close_socket();
    for (int i = 0; i < 50 && f.server->clients() == 16; ++i) f.server->step(2);
    CHECK(f.server->clients() == 15);
}

TEST_CASE("clients over the limit are refused, shutdown sends close frames", "[server]") {
    ServerFixture f("secret", 2);
    WsTestClient a(f.server->port(), f.pump()), b(f.server->port(), f.pump());
    expect_hello(a, f);
    expect_hello(b, f);
    WsTestClient c(f.server->port(), f.pump());
    std::optional<WsMessage> m;
    while ((m = c.receive(f.pump(), 3000)) && m->opcode != 8) {}
    REQUIRE(m);
    CHECK(m->close_code() == 1013);
    CHECK(f.server->metrics_text().find("lightcast_refused_handshakes_total 1\n") != std::string::npos);
    f.server->shutdown();
    while ((m = a.receive([] {}, 2000)) && m->opcode != 8) {}
    REQUIRE(m);
    CHECK(m->close_code() == 1001);
}

TEST_CASE("message and light-edit floods are rate limited, then closed with 1008", "[server][limits]") {
    ServerFixture f("secret", 64, [](RenderServerOptions& o) {
        o.max_message_rate = 20.0;
        o.max_edit_rate = 2.0;
    });
    {   // 60 pings at once: the first burst (20) is answered, the rest dropped
        // with rate_limited; the 11th bad message closes it.
        WsTestClient flood(f.server->port(), f.pump());
        expect_hello(flood, f);
        for (int i = 0; i < 60; ++i) flood.send_text(R"({"type":"ping","v":1,"id":)" + std::to_string(i) + R"(,"time":1})");
        int pongs = 0, limited = 0, close = 0;
        while (auto m = flood.receive(f.pump(), 3000)) {
            if (m->opcode == 8) { close = m->close_code(); break; }
            if (m->opcode != 1) continue;
            pongs += m->text().find("\"pong\"") != std::string::npos;
            limited += m->text().find("rate_limited") != std::string::npos;
        }
        CHECK(pongs >= 19);
        CHECK(pongs <= 22);
        CHECK(limited == 11);
        CHECK(close == 1008);
    }
    {   // Light edits with the right token: 2 per second, bursts of 2.
        WsTestClient editor(f.server->port(), f.pump());
        expect_hello(editor, f);
        for (int i = 0; i < 5; ++i)
            editor.send_text(R"({"type":"light","token":"secret","op":"change","index":0,"intensity":)" +
                             std::to_string(5 + i) + "}");
        int lights = 0, limited = 0;
        for (int i = 0; i < 400 && lights + limited < 1 + 2 + 3; ++i) {
            auto m = editor.receive(f.pump(), 50);
            if (!m || m->opcode != 1) continue;
            lights += m->text().find("\"type\":\"lights\"") != std::string::npos;
            limited += m->text().find("rate_limited") != std::string::npos;
        }
        CHECK(lights == 1 + 2);   // the list after hello, then one per accepted edit
        CHECK(limited == 3);
        CHECK_FALSE(editor.closed());
        // A steady editor within the rate is never limited.
        limited = 0;
        for (int i = 0; i < 3; ++i) {
            const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(600);
            while (std::chrono::steady_clock::now() < until) f.server->step(5);
            editor.send_text(R"({"type":"light","token":"secret","op":"change","index":0,"intensity":9})");
            if (auto t = next_text_of_type(editor, f, "lights")) continue;
            FAIL("no lights list after a steady edit");
        }
    }
}

TEST_CASE("CORS headers go to allowed origins only, and /metrics says its format", "[server][limits]") {
    ServerFixture f("secret", 64, [](RenderServerOptions& o) { o.network.allowed_origins = {"https://app.example"}; });
    auto headers_of = [&](const std::string& path, const std::string& origin) {
        std::string headers;
        const int status =
            http_get(f.server->port(), path, f.pump(), 5000, origin.empty() ? "" : "Origin: " + origin + "\r\n", &headers).first;
        CHECK(status == 200);
        for (char& ch : headers) ch = char(std::tolower(static_cast<unsigned char>(ch)));
        return headers;
    };
    for (const char* path : {"/scene/scene.gltf", "/status", "/metrics"}) {
        INFO(path);
        CHECK(headers_of(path, "https://app.example").find("access-control-allow-origin: https://app.example") !=
              std::string::npos);
        CHECK(headers_of(path, "https://evil.example").find("access-control-allow-origin") == std::string::npos);
        CHECK(headers_of(path, "null").find("access-control-allow-origin") == std::string::npos);
        CHECK(headers_of(path, "").find("access-control-allow-origin") == std::string::npos);
    }
    CHECK(headers_of("/scene/scene.gltf", "https://evil.example").find("vary: origin") != std::string::npos);
    CHECK(headers_of("/metrics", "").find("content-type: text/plain; version=0.0.4") != std::string::npos);
    // Without --allow-origin no page of another origin may read anything.
    ServerFixture open;
    std::string headers;
    http_get(open.server->port(), "/status", open.pump(), 5000, "Origin: https://app.example\r\n", &headers);
    for (char& ch : headers) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    CHECK(headers.find("access-control-allow-origin") == std::string::npos);
}

TEST_CASE("only the server's own and allowed origins may open the WebSocket", "[server][limits]") {
    ServerFixture f("secret", 64, [](RenderServerOptions& o) { o.network.allowed_origins = {"https://app.example"}; });
    auto connects = [&](const std::string& headers) {
        try {
            WsTestClient c(f.server->port(), f.pump(), "lightcast.v1", headers);
            expect_hello(c, f);
            return true;
        } catch (const std::runtime_error& e) {
            INFO(e.what());
            CHECK(std::string(e.what()).find("403") != std::string::npos);
            return false;
        }
    };
    CHECK(connects("Origin: https://app.example\r\n"));
    CHECK(connects("Origin: http://127.0.0.1\r\n"));        // same host as the Host header: its own page
    CHECK_FALSE(connects("Origin: https://evil.example\r\n"));
    CHECK_FALSE(connects("Origin: https://app.example.evil\r\n"));
    CHECK_FALSE(connects(""));                                 // no Origin at all
    const auto status = nlohmann::json::parse(http_get(f.server->port(), "/status", f.pump()).second);
    CHECK(status["refused_handshakes"] == 3);
}

namespace {

// Arms faults for one test and disarms them however it ends.
struct ScopedFaults {
    explicit ScopedFaults(const std::string& spec) { set_faults(spec); }
    ~ScopedFaults() { set_faults(""); }
};

int close_code_of(WsTestClient& c, ServerFixture& f) {
    while (auto m = c.receive(f.pump(), 3000))
        if (m->opcode == 8) return m->close_code();
    return 0;
}

}  // namespace

TEST_CASE("an encoder failure closes only that client's stream, with 1011", "[server][faults]") {
    ServerFixture f;
    WsTestClient a(f.server->port(), f.pump()), b(f.server->port(), f.pump());
    expect_hello(a, f);
    expect_hello(b, f);
    REQUIRE(next_frame(a, f));
    REQUIRE(next_frame(b, f));
    const std::vector<int> ids = f.server->client_ids();
    REQUIRE(ids.size() == 2);
    {
        ScopedFaults fault("encoder@1");   // the next encode fails: client a's (ids in order)
        a.send_text(camera_json(1.0, {0.2f, 1.1f, 3.3f}));
        CHECK(close_code_of(a, f) == 1011);
    }
    // b goes on: its camera still brings frames.
    b.send_text(camera_json(1.0, {-0.3f, 1.0f, 3.2f}));
    b.send_text(camera_json(1.1, {-0.4f, 1.0f, 3.2f}));
    CHECK(next_frame(b, f));
    for (int i = 0; i < 20 && f.server->clients() > 1; ++i) f.server->step(2);
    CHECK(f.server->clients() == 1);
}

TEST_CASE("the shared encoder recovers from one failure with a key frame; failing on and on is a ServerFault", "[server][faults]") {
    ServerFixture f("secret", 64, [](RenderServerOptions& o) { o.per_client_specular = false; });
    WsTestClient c(f.server->port(), f.pump());
    expect_hello(c, f);
    REQUIRE(next_frame(c, f));
    {
        ScopedFaults fault("encoder@1");
        c.send_text(camera_json(1.0, {0.2f, 1.1f, 3.3f}));
        c.send_text(camera_json(1.1, {0.3f, 1.1f, 3.3f}));
        const auto frame = next_frame(c, f);
        REQUIRE(frame);
        CHECK(frame->first.key_frame);   // a new encoder: the stream restarts with a key frame
    }
    ScopedFaults fault("encoder");   // every encode fails from now on
    bool threw = false;
    try {
        for (int i = 0; i < 20; ++i) {
            c.send_text(camera_json(2.0 + i, {0.2f + 0.05f * i, 1.1f, 3.3f}));
            for (int k = 0; k < 10; ++k) f.server->step(2);
        }
    } catch (const ServerFault& e) {
        threw = true;
        CHECK(std::string(e.what()).find("failed 3 frames in a row") != std::string::npos);
    }
    CHECK(threw);
    CHECK(close_code_of(c, f) == 1011);
}

TEST_CASE("a lost GPU context or GL_OUT_OF_MEMORY closes every client with 1011 and stops the server", "[server][faults]") {
    const std::string which = GENERATE(std::string("gl-context-lost"), std::string("gl-out-of-memory"));
    INFO(which);
    ServerFixture f;
    WsTestClient c(f.server->port(), f.pump());
    expect_hello(c, f);
    REQUIRE(next_frame(c, f));
    ScopedFaults fault(which);
    CHECK_THROWS_AS([&] { for (int i = 0; i < 100; ++i) f.server->step(2); }(), ServerFault);
    std::optional<WsMessage> m;
    while ((m = c.receive([] {}, 2000)) && m->opcode != 8) {}
    REQUIRE(m);
    CHECK(m->close_code() == 1011);
}

TEST_CASE("a served scene file that vanishes is written again", "[server][faults]") {
    ServerFixture f("secret", 64, [](RenderServerOptions& o) { o.file_check_interval_s = 0.05; });
    const auto gltf = f.dir / "scene" / "scene.gltf";
    REQUIRE(std::filesystem::exists(gltf));
    const auto size = std::filesystem::file_size(gltf);
    std::filesystem::remove_all(f.dir / "scene");
    for (int i = 0; i < 100 && !std::filesystem::exists(gltf); ++i) f.server->step(2);
    REQUIRE(std::filesystem::exists(gltf));
    CHECK(std::filesystem::file_size(gltf) == size);
    const auto [status, body] = http_get(f.server->port(), "/scene/scene.gltf", f.pump());
    CHECK(status == 200);
    CHECK(body.find("\"asset\"") != std::string::npos);
}
