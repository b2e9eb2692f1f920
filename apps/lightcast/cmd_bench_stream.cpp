// lightcast bench stream: the lightmap stream over a real socket against
// pixel streaming of the same walkthrough, and server time per frame with
// several clients.
#include "apps/common/cli_args.h"
#include "apps/common/gi_setup.h"
#include "apps/common/render_server.h"
#include "apps/common/scene_setup.h"
#include "apps/common/session.h"
#include "apps/lightcast/commands.h"
#include "engine/direct_renderer.h"
#include "engine/log.h"
#include "gi/gi_sources.h"
#include "apps/common/experiments.h"
#include "streaming/lightmap_codec.h"
#include "streaming/ws_client.h"
#ifdef LC_HAVE_H264_DECODER
#include "streaming/h264_decoder.h"
#endif

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <numeric>

namespace lc {
namespace {

#ifdef LC_HAVE_H264_DECODER
// The lightmap as a client decodes it from a key frame at `codec`: the view
// layout (RGB and A), or with `direction` the directional one (RGB and the
// gradient, decoded into `decoded_direction`).
FloatImage through_codec(const FloatImage& lightmap, const FloatImage* direction, const CodecOptions& codec,
                         FloatImage* decoded_direction) {
    const ToneCurve curve = fit_tone_curve(lightmap);
    LightmapEncoder encoder(lightmap.width, codec, curve,
                            direction ? FrameLayout::DirectionalL1 : FrameLayout::RgbLeftAlphaRight);
    return decoded_key_frame(encoder.encode(lightmap, direction, true), curve, direction ? decoded_direction : nullptr);
}

// The GI of a picture lit by the baker's lightmap as a client decodes it.
std::unique_ptr<LightmapGi> decoded_gi_of(const LightmapBaker& baker, const CodecOptions& codec) {
    if (!baker.directional()) return std::make_unique<LightmapGi>(through_codec(baker.read_lightmap(), nullptr, codec, nullptr));
    const FloatImage direction = baker.read_texture(baker.direction());
    FloatImage decoded_direction;
    const FloatImage decoded = through_codec(baker.read_lightmap(), &direction, codec, &decoded_direction);
    return std::make_unique<LightmapGi>(decoded, decoded_direction);
}
#endif

std::string camera_message(const CameraPose& p, double interval) {
    proto::CameraMsg m;
    m.position = glm::dvec3(p.position);
    m.orientation = glm::dquat(p.orientation);
    m.fov_y_deg = glm::degrees(p.yfov);
    m.aspect = p.aspect;
    m.time = p.time;
    m.frame_interval = interval;
    return proto::to_json(m);
}

std::string light_message(const LightEvent& e, const std::string& token) {
    nlohmann::json j = {{"type", "light"}, {"token", token}, {"op", "change"}, {"index", e.light}};
    if (e.position) j["position"] = {e.position->x, e.position->y, e.position->z};
    if (e.direction) j["direction"] = {e.direction->x, e.direction->y, e.direction->z};
    if (e.color) j["color"] = {e.color->x, e.color->y, e.color->z};
    if (e.intensity) j["intensity"] = *e.intensity;
    return j.dump();
}

struct StreamRun {
    std::uint64_t bytes = 0;   // lightmap frames received by client 0
    std::uint64_t first_frame_bytes = 0;   // its first (key) frame
    std::uint64_t camera_phase_bytes = 0;  // after it, before the light change (only cameras move)
    double camera_phase_s = 0.0;
    std::vector<double> frame_ms;
    std::vector<std::uint64_t> frame_bytes;   // what client 0 received after each server frame
    std::vector<std::string> frame_strategy;  // what the server's frame computed
    std::vector<std::size_t> frame_marked;    // texels it computed
    int frames_received = 0;
    bool settled = false;   // the light change's fill and bounces were done by the last frame
};

StreamRun run_clients(const Scene& scene, const SessionScript& script, RenderServerOptions o, int clients) {
    const float view_spacing = std::max(scene.bounds().radius(), 1e-3f);
    const std::string token = "bench";
    o.token = token;
    RenderServer server(scene, o);
    auto pump = [&] { server.service(0); };
    std::vector<std::unique_ptr<WsClient>> cs;
    for (int i = 0; i < clients; ++i) cs.push_back(std::make_unique<WsClient>(server.port(), pump));
    for (auto& c : cs) c->receive(pump, 5000);   // hello
    StreamRun run;
    bool lights_changed = false;
    auto drain = [&](int wait_ms) {
        for (int round = 0; round < 3; ++round) {
            pump();
            for (std::size_t i = 0; i < cs.size(); ++i)
                while (auto m = cs[i]->receive(pump, i == 0 ? wait_ms : 0)) {
                    if (m->opcode == 2 && i == 0) {
                        if (run.frames_received == 0) run.first_frame_bytes = m->data.size();
                        else if (!lights_changed) run.camera_phase_bytes += m->data.size();
                        run.bytes += m->data.size();
                        if (!run.frame_bytes.empty()) run.frame_bytes.back() += m->data.size();
                        ++run.frames_received;
                    }
                    if (i == 0) wait_ms = 0;
                }
        }
    };
    std::size_t next_event = 0;
    for (int f = 0; f < script.frame_count(); ++f) {
        const double t = f / script.fps;
        while (next_event < script.events.size() && script.events[next_event].time <= t) {
            cs.front()->send_text(light_message(script.events[next_event++], token));
            lights_changed = true;
        }
        if (!lights_changed) run.camera_phase_s = t + 1.0 / script.fps;
        // Every client has its own view (client i looks from a little to the
        // side of client 0), so each one's specular part is its own work.
        for (std::size_t i = 0; i < cs.size(); ++i) {
            CameraPose pose = script.pose_at(t);
            pose.position += glm::vec3(0.02f * float(i), 0.0f, 0.0f) * view_spacing;
            cs[i]->send_text(camera_message(pose, 1.0 / script.fps));
        }
        for (int i = 0; i < 5; ++i) pump();   // let the server read them
        const auto start = std::chrono::steady_clock::now();
        server.frame();
        run.frame_bytes.push_back(0);
        run.frame_strategy.push_back(to_string(server.last_frame().strategy));
        run.frame_marked.push_back(server.last_frame().marked);
        run.frame_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
        drain(200);
    }
    drain(500);
    run.settled = !server.light_settling();
    if (!run.settled)
        log_warn("bench stream: the walkthrough ended before the light change settled (its fill and bounces): what "
                 "is left would be sent later; raise --idle-frames");
    server.shutdown();
    return run;
}

double percentile(std::vector<double> v, double p) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))];
}

}  // namespace

int run_bench_stream(int argc, char** argv) {
    ArgParser args("lightcast bench stream [options] --out DIR",
                   "Runs a walkthrough (camera motion, a light change, stillness) against an in-process\n"
                   "server over real 127.0.0.1 sockets and reports the lightmap stream's bitrate against\n"
                   "pixel streaming: the same walkthrough rendered with lightmap GI at --client-size and\n"
                   "encoded with the same x264 settings (its CRF: --pixel-crf), and what each codec does to the\n"
                   "picture a viewer sees (SSIM against the unencoded picture; in a build with libavcodec), which\n"
                   "is what makes the two streams' bytes comparable (with a directional stream in the run the\n"
                   "pictures show its specular, from the decoded gradient; else the view mode's A). Then the\n"
                   "server time per frame with each client count of --clients (each client moves its own camera),\n"
                   "per stream mode, and each mode's stream (whole walkthrough, steady, while only cameras move).\n"
                   "Writes results.json.");
    add_scene_options(args);
    add_gl_option(args);
    add_camera_options(args);
    add_gi_options(args);
    add_stream_options(args);
    args.option("--move-frames", "N", "frames of camera motion", "60")
        .option("--idle-frames", "N", "frames of stillness after the light change (enough for it to settle: its\n"
                "fill and bounces take (bounces) x (lightmap / fill-rows) + 1 frames; a warning says if not)", "30")
        .option("--fill-rows", "N", "fill budget: lightmap rows per frame", "64")
        .option("--crf", "Q", "x264 constant quality for both streams", "18")
        .option("--pixel-crf", "Q", "the pixel stream's own constant quality (default: --crf), to compare a\n"
                "lightmap at one quality with pixels at another")
        .option("--client-size", "WxH", "pixel-streaming frame size", "1920x1080")
        .option("--clients", "LIST", "client counts for the server-time runs", "1,8,32")
        .option("--streams", "LIST", "per-client (each client's own specular part and encoder), shared (one\n"
                "broadcast stream, specular of the newest camera) and/or directional (one stream, view-independent\n"
                "specular; added by --specular directional)", "per-client,shared")
        .option("--out", "DIR", "output folder", "bench-stream");
    if (!args.parse(argc, argv, 2)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    RenderServerOptions o;
    o.bake = bake_options_from_args(args);
    o.fill_rows_per_frame = parse_int("--fill-rows", args.require("--fill-rows"), 1, 16384);
    o.codec.crf = parse_float("--crf", args.require("--crf"));
    const float pixel_crf = args.get("--pixel-crf") ? parse_float("--pixel-crf", *args.get("--pixel-crf")) : o.codec.crf;
    if (!(o.codec.crf >= 0 && o.codec.crf <= 51) || !(pixel_crf >= 0 && pixel_crf <= 51))
        throw UsageError("--crf and --pixel-crf take x264 CRF values 0..51");
    const StreamChoices stream = stream_choices_from_args(args);
    stream.apply_to(o);
    const int move = parse_int("--move-frames", args.require("--move-frames"), 2, 100000);
    const int idle = parse_int("--idle-frames", args.require("--idle-frames"), 1, 100000);
    const auto [cw, ch] = parse_size("--client-size", args.require("--client-size"));
    const std::vector<int> client_counts = parse_int_list("--clients", args.require("--clients"), 1, 1000);
    const std::filesystem::path out = args.require("--out");
    std::filesystem::create_directories(out);
    o.network.port = 0;
    o.network.web_root = out;
    const ScopedSceneDir scene_dir("bench-stream");   // outlives the server
    o.network.scene_root = scene_dir.path;
    o.network.max_clients = 2000;

    Scene scene = load_scene_from_args(args);
    const Camera start = camera_from_args(args, scene);
    atlas_for_lightmap(scene, o.bake.lightmap);
    auto context = create_context_from_args(args, cw, ch);
    const SessionScript script = move_then_light_change(scene, start, move, 1 + idle);
    const double seconds = script.frame_count() / script.fps;

    nlohmann::json results;
    results["scene"] = scene.source;
    results["gl"] = context->describe();
    results["lightmap"] = o.bake.lightmap;
    results["frames"] = script.frame_count();
    results["fps"] = script.fps;
    results["crf"] = o.codec.crf;
    results["pixel_crf"] = pixel_crf;
    results["quantizer"] = o.codec.steady_quantizer ? "steady" : "adaptive";
    results["hold_out_of_view"] = o.hold_out_of_view;
    results["hold_bounces"] = o.hold_bounces;
    results["direction_qp"] = o.codec.direction_qp_offset;

    // Server time with 1, 8, 32 clients, per stream mode; the bitrate from the first run.
    std::vector<std::string> modes;
    for (const std::string& item : comma_items(args.require("--streams"))) {
        if (item != "per-client" && item != "shared" && item != "directional")
            throw UsageError("--streams " + item + ": expected per-client, shared or directional");
        modes.push_back(item);
    }
    // --specular directional: its one stream beside the view modes' two.
    if (o.bake.specular == SpecularMode::Directional && std::find(modes.begin(), modes.end(), "directional") == modes.end())
        modes.push_back("directional");
    nlohmann::json by_mode = nlohmann::json::object(), stream_of_mode = nlohmann::json::object();
    double lightmap_kbps = 0.0, lightmap_steady_kbps = 0.0;
    for (const std::string& mode : modes) {
        o.per_client_specular = mode == "per-client";
        o.bake.specular = mode == "directional" ? SpecularMode::Directional : SpecularMode::View;
        for (int n : client_counts) {
            log_info("bench stream: ", n, " client(s), ", mode, " streams");
            const StreamRun run = run_clients(scene, script, o, n);
            const double mean = std::accumulate(run.frame_ms.begin(), run.frame_ms.end(), 0.0) / run.frame_ms.size();
            by_mode[mode][std::to_string(n)] = {{"mean_frame_ms", mean}, {"p95_frame_ms", percentile(run.frame_ms, 0.95)},
                                                {"frames_received_by_client_0", run.frames_received},
                                                {"settled", run.settled},
                                                {"bytes_received_by_client_0", run.bytes}};
            if (!stream_of_mode.contains(mode)) {
                // Where the bytes come from: client 0's bytes after each server frame.
                std::ofstream csv(out / ("frames_" + mode + ".csv"));
                csv << "frame,strategy,marked,bytes_to_client_0,server_ms\n";
                for (std::size_t f = 0; f < run.frame_bytes.size(); ++f)
                    csv << f << ',' << run.frame_strategy[f] << ',' << run.frame_marked[f] << ',' << run.frame_bytes[f] << ','
                        << run.frame_ms[f] << '\n';
                // Client 0's stream in this mode's first run: whole walkthrough,
                // without its first key frame, and while only cameras moved.
                stream_of_mode[mode] = {
                    {"clients", n},
                    {"kbps", run.bytes * 8.0 / 1000.0 / seconds},
                    {"steady_kbps", (run.bytes - run.first_frame_bytes) * 8.0 / 1000.0 / seconds},
                    {"camera_only_kbps", run.camera_phase_s > 0 ? run.camera_phase_bytes * 8.0 / 1000.0 / run.camera_phase_s : 0.0}};
            }
            if (lightmap_kbps == 0.0) {
                lightmap_kbps = run.bytes * 8.0 / 1000.0 / seconds;
                lightmap_steady_kbps = (run.bytes - run.first_frame_bytes) * 8.0 / 1000.0 / seconds;
            }
        }
    }
    results["server_time_per_frame"] = by_mode;

    // Pixel streaming: every frame rendered (direct + lightmap GI) and encoded.
    log_info("bench stream: pixel streaming at ", cw, "x", ch);
    GpuScene gpu(scene);
    DirectRenderer renderer(gpu, {1024});
    std::vector<Light> lights = scene.lights;
    // With a directional stream in the run, the pictures show its specular
    // (each client's own eye from the gradient), else the view mode's A.
    const bool directional_pictures = std::find(modes.begin(), modes.end(), "directional") != modes.end();
    BakeOptions picture_bake = o.bake;
    picture_bake.specular = directional_pictures ? SpecularMode::Directional : SpecularMode::View;
    auto baker = std::make_unique<LightmapBaker>(gpu, renderer.lights(), picture_bake);
    baker->bake();
    LightmapGi gi(baker->lightmap(), directional_pictures ? baker->direction() : 0);
    renderer.set_gi(&gi);
    // The pixel stream at its cheaper of the two quantizer models (the
    // lightmap's own, and x264's defaults for pictures): both are reported.
    CodecOptions pixel_codec = o.codec;
    pixel_codec.crf = pixel_crf;
    CodecOptions pixel_codec_other = pixel_codec;
    pixel_codec_other.steady_quantizer = !o.codec.steady_quantizer;
    FrameEncoder encoder(cw, ch, pixel_codec), encoder_other(cw, ch, pixel_codec_other);
    std::uint64_t pixel_bytes = 0, pixel_first_bytes = 0, other_bytes = 0, other_first_bytes = 0;
    // What each codec does to the picture (display luminance SSIM against
    // the unencoded picture, every frame): the decoded pixel streams, and
    // the picture lit by the lightmap decoded at --crf.
    [[maybe_unused]] double pixel_ssim = 0, other_ssim = 0, lightmap_ssim = 0;   // stay 0 without libavcodec
#ifdef LC_HAVE_H264_DECODER
    H264Decoder pixel_decoder, other_decoder;
    std::unique_ptr<LightmapGi> decoded_gi;
#endif
    std::size_t next_event = 0;
    for (int f = 0; f < script.frame_count(); ++f) {
        const double t = f / script.fps;
        bool changed = false;
        while (next_event < script.events.size() && script.events[next_event].time <= t) {
            const LightEvent& e = script.events[next_event++];
            if (e.position) lights[e.light].position = *e.position;
            if (e.direction) lights[e.light].direction = *e.direction;
            if (e.intensity) lights[e.light].intensity = *e.intensity;
            changed = true;
        }
        if (changed) {
            renderer.set_lights(lights);
            baker->bake();
        }
        const Camera view = camera_of_pose(script.pose_at(t), scene);
        const FloatImage frame = renderer.render(view, cw, ch);
        const ByteImage display = to_display(frame);
        const std::vector<std::uint8_t> au = encoder.encode(display, f == 0), au_other = encoder_other.encode(display, f == 0);
        const std::size_t size = au.size(), other = au_other.size();
        if (f == 0) pixel_first_bytes = size, other_first_bytes = other;
        pixel_bytes += size;
        other_bytes += other;
#ifdef LC_HAVE_H264_DECODER
        if (changed || !decoded_gi) decoded_gi = decoded_gi_of(*baker, o.codec);
        ByteImage decoded, decoded_other;
        if (!pixel_decoder.decode(au, decoded) || !other_decoder.decode(au_other, decoded_other))
            throw std::runtime_error("bench stream: a pixel frame decoded to no picture");
        pixel_ssim += ssim_luminance(decoded, display) / script.frame_count();
        other_ssim += ssim_luminance(decoded_other, display) / script.frame_count();
        renderer.set_gi(decoded_gi.get());
        lightmap_ssim += ssim_luminance(to_display(renderer.render(view, cw, ch)), display) / script.frame_count();
        renderer.set_gi(&gi);
#endif
    }
    const auto kbps = [&](std::uint64_t bytes) { return bytes * 8.0 / 1000.0 / seconds; };
    const char* model = o.codec.steady_quantizer ? "steady" : "adaptive";
    const char* other_model = o.codec.steady_quantizer ? "adaptive" : "steady";
    results["pixel_stream_by_quantizer"] = {
        {model, {{"kbps", kbps(pixel_bytes)}, {"steady_kbps", kbps(pixel_bytes - pixel_first_bytes)}}},
        {other_model, {{"kbps", kbps(other_bytes)}, {"steady_kbps", kbps(other_bytes - other_first_bytes)}}}};
    std::printf("pixel stream: %s quantizer %.0f kbit/s, %s %.0f kbit/s; the cheaper is the baseline\n", model,
                kbps(pixel_bytes), other_model, kbps(other_bytes));
    if (other_bytes < pixel_bytes) {
        pixel_bytes = other_bytes;
        pixel_first_bytes = other_first_bytes;
        pixel_ssim = other_ssim;
    }
#ifdef LC_HAVE_H264_DECODER
    // Equal quality is what makes the two streams' bytes comparable.
    results["picture_ssim_after_codec"] = {{"pixel_stream", pixel_ssim}, {"pixel_crf", pixel_crf},
                                           {"lightmap_stream", lightmap_ssim}, {"lightmap_crf", o.codec.crf},
                                           {"note", "mean over the walkthrough's frames of the display picture's luminance SSIM "
                                                    "against the unencoded picture: the decoded pixel stream (the baseline's "
                                                    "quantizer), and the picture lit by the lightmap decoded from a key frame "
                                                    "(the directional layout, its specular from the decoded gradient, if the "
                                                    "run has a directional stream; else the view layout)"},
                                           {"lightmap_layout", directional_pictures ? "directional_l1" : "rgb_left_alpha_right"}};
    std::printf("what the codecs do to the picture (SSIM against the unencoded one): pixel stream %.4f (crf %g), "
                "lightmap stream %.4f (crf %g, %s layout)\n", pixel_ssim, pixel_crf, lightmap_ssim, o.codec.crf,
                directional_pictures ? "directional" : "view");
#endif
    const double pixel_kbps = pixel_bytes * 8.0 / 1000.0 / seconds;
    results["lightmap_stream_kbps"] = lightmap_kbps;
    results["pixel_stream_kbps"] = pixel_kbps;
    results["pixel_stream_size"] = {cw, ch};
    results["lightmap_over_pixel"] = pixel_kbps > 0 ? lightmap_kbps / pixel_kbps : 0.0;
    // Without each stream's first (key) frame: what a longer session costs per second.
    const double pixel_steady_kbps = (pixel_bytes - pixel_first_bytes) * 8.0 / 1000.0 / seconds;
    results["lightmap_stream_steady_kbps"] = lightmap_steady_kbps;
    results["pixel_stream_steady_kbps"] = pixel_steady_kbps;
    results["lightmap_over_pixel_steady"] = pixel_steady_kbps > 0 ? lightmap_steady_kbps / pixel_steady_kbps : 0.0;
    for (auto& [mode, st] : stream_of_mode.items()) {
        st["over_pixel"] = pixel_kbps > 0 ? st["kbps"].get<double>() / pixel_kbps : 0.0;
        st["over_pixel_steady"] = pixel_steady_kbps > 0 ? st["steady_kbps"].get<double>() / pixel_steady_kbps : 0.0;
    }
    results["lightmap_stream_by_mode"] = stream_of_mode;
    std::ofstream(out / "results.json") << results.dump(2) << '\n';
    std::printf("lightmap stream %.0f kbit/s, pixel stream (%dx%d) %.0f kbit/s, ratio %.3f; without the first key frames "
                "%.0f vs %.0f kbit/s, ratio %.3f\n", lightmap_kbps, cw, ch, pixel_kbps, lightmap_kbps / std::max(pixel_kbps, 1e-9),
                lightmap_steady_kbps, pixel_steady_kbps, lightmap_steady_kbps / std::max(pixel_steady_kbps, 1e-9));
    for (const auto& [mode, st] : stream_of_mode.items())
        std::printf("%s streams: %.0f kbit/s (ratio %.3f), without the first key frame %.0f kbit/s (ratio %.3f), while "
                    "only cameras move %.1f kbit/s\n",
                    mode.c_str(), st["kbps"].get<double>(), st["over_pixel"].get<double>(), st["steady_kbps"].get<double>(),
                    st["over_pixel_steady"].get<double>(), st["camera_only_kbps"].get<double>());
    for (const std::string& mode : modes)
        for (int n : client_counts)
            std::printf("server time per frame with %d client(s), %s streams: mean %.1f ms, p95 %.1f ms\n", n, mode.c_str(),
                        by_mode[mode][std::to_string(n)]["mean_frame_ms"].get<double>(),
                        by_mode[mode][std::to_string(n)]["p95_frame_ms"].get<double>());
    std::printf("wrote %s/results.json\n", out.c_str());
    return 0;
}

}  // namespace lc
