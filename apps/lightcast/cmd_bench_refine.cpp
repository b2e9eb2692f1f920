// lightcast bench refine: error against the converged reference over wall
// time while the render server refines after a light change, with the
// stream's bitrate; the GPU path tracer's speed next to Embree's; and the
// server's frame times during a camera-only walk with refinement on and off.
#include "apps/common/cli_args.h"
#include "apps/common/gi_setup.h"
#include "apps/common/png_plot.h"
#include "apps/common/render_server.h"
#include "apps/common/scene_setup.h"
#include "apps/common/svg_plot.h"
#include "apps/lightcast/commands.h"
#include "engine/log.h"
#include "gi/dead_reckoning.h"
#include "gi/lightmap_error.h"
#include "gi/reference_cache.h"
#include "gi/reference_tracer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <thread>

namespace lc {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct CurvePoint {
    double t_s = 0.0, relative_rmse = 0.0, mean_ratio = 0.0, kbps = 0.0, samples_per_texel = 0.0;
    double vct_relative_rmse = 0.0;   // the cone tracer's own lightmap at the same time
    std::size_t open_texels = 0;
};

struct WalkTimes {
    std::vector<double> frame_ms;
    double max() const { return frame_ms.empty() ? 0.0 : *std::max_element(frame_ms.begin(), frame_ms.end()); }
    double percentile(double p) const {
        if (frame_ms.empty()) return 0.0;
        std::vector<double> v = frame_ms;
        std::sort(v.begin(), v.end());
        return v[std::min(v.size() - 1, std::size_t(p * double(v.size())))];
    }
};

// Frames at the server's rate for `seconds` while the local camera orbits;
// the times of its camera-only frames.
WalkTimes camera_walk(RenderServer& server, const Camera& camera, double fps, double seconds, float aspect) {
    WalkTimes w;
    const glm::vec3 right = glm::normalize(glm::cross(camera.forward, camera.up));
    const auto start = Clock::now();
    auto next = start;
    for (int f = 0; seconds_since(start) < seconds; ++f) {
        std::this_thread::sleep_until(next);
        next += std::chrono::microseconds(static_cast<long long>(1e6 / fps));
        const float a = 0.02f * float(f);
        server.set_local_camera(pose_looking_at(seconds_since(start), camera.position + right * (0.3f * std::sin(a)),
                                                camera.position + camera.forward * 3.0f, camera.yfov, aspect));
        const auto t = Clock::now();
        server.frame();
        // Camera-only frames: the light change's own frames (fill, bounce feedback) cost the same either way.
        if (server.last_frame().strategy == Strategy::CameraOnly)
            w.frame_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t).count());
    }
    return w;
}

}  // namespace

int run_bench_refine(int argc, char** argv) {
    ArgParser args("lightcast bench refine [options] --out DIR",
                   "Progressive refinement against the converged path-traced reference, over wall time. A render\n"
                   "server (in process, no network) loads the scene with its lights at a quarter of their\n"
                   "intensity, then the lights change to full intensity (t = 0): the cone tracer's answer\n"
                   "comes at once, then the paths: the gpu engine in each frame's spare time (--refine-ms at\n"
                   "most), the cpu engine on background threads throughout. Every --sample-s of wall time\n"
                   "(measuring excluded, the cpu engine's workers paused meanwhile) the published lightmap is\n"
                   "measured against the reference (noise-corrected relative RMSE, mean ratio; the cone\n"
                   "tracer's own lightmap too) and the bitrate of one client's stream (the frames the server\n"
                   "would send, encoded with libx264) is taken. Then a camera-only walk with refinement on and\n"
                   "off gives the server's frame times.\n"
                   "Writes DIR/results.json (curve: t_s, relative_rmse, mean_ratio, kbps, samples_per_texel),\n"
                   "DIR/refine_error.svg/.png and DIR/refine_kbps.svg/.png. The reference is cached as for\n"
                   "bench sweep (same flags, same keys). Scenes: builtin:NAME or any glTF path (the shared test\n"
                   "scenes live in ../shared/scenes/; see docs/results.md for their lights).");
    add_scene_options(args);
    add_gl_option(args);
    add_camera_options(args);
    add_gi_options(args);
    add_refine_options(args);
    args.option("--seconds", "T", "wall time of refinement measured after the light change", "30")
        .option("--refine-ms", "MS", "path tracing per frame at most (and never past the frame period)", "20")
        .option("--fps", "F", "server frames per second", "30")
        .option("--sample-s", "S", "wall time between two error measurements", "1")
        .option("--walk-seconds", "W", "camera-only walk with refinement on, then off (0: no walk)", "10")
        .option("--out", "DIR", "output folder", "bench-refine");
    add_reference_sampling_options(args);
    if (!args.parse(argc, argv, 2)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    std::string command = "lightcast";
    for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
    BakeOptions bake = bake_options_from_args(args);
    if (bake.lightmap % 2) throw UsageError("--lightmap must be even for the video frame");
    const double seconds = parse_float("--seconds", args.require("--seconds"));
    const double refine_ms = parse_float("--refine-ms", args.require("--refine-ms"));
    const double fps = parse_float("--fps", args.require("--fps"));
    const double sample_s = parse_float("--sample-s", args.require("--sample-s"));
    const double walk_s = parse_float("--walk-seconds", args.require("--walk-seconds"));
    if (!(seconds > 0.0) || !(refine_ms > 0.0) || !(fps > 0.0 && fps <= 240.0) || !(sample_s > 0.0) || !(walk_s >= 0.0))
        throw UsageError("--seconds, --refine-ms, --sample-s must be > 0, --fps in (0, 240], --walk-seconds >= 0");
    ReferenceOptions ref_options = reference_sampling_from_args(args);
    ref_options.lightmap = bake.lightmap;
    const auto cache_dir = reference_cache_from_args(args);
    const RefineOptions refine_options = refine_options_from_args(args);
    const std::filesystem::path out = args.require("--out");
    std::filesystem::create_directories(out);

    Scene scene = load_scene_from_args(args);
    const Camera camera = camera_from_args(args, scene);
    atlas_for_lightmap(scene, bake.lightmap);
    const ReferenceResult reference = acquire_reference(scene, ref_options, cache_dir);
    const std::vector<std::uint8_t> mask = reference_mask(reference.lightmap);
    auto context = create_context_from_args(args);

    // The server starts with dimmed lights; t = 0 is the edit back to full.
    const std::vector<Light> full = scene.lights;
    Scene dimmed = scene;
    for (Light& l : dimmed.lights) l.intensity *= 0.25f;
    RenderServerOptions o;
    o.listen = false;
    o.bake = bake;
    o.fps = fps;
    o.refine = true;
    o.refine_ms = refine_ms;
    o.refine_options = refine_options;
    o.codec.fps = static_cast<int>(std::lround(fps));
    RenderServer server(dimmed, o);
    LightmapEncoder encoder(bake.lightmap, o.codec, server.options().curve);
    const float aspect = 16.0f / 9.0f;
    server.set_local_camera(pose_looking_at(0.0, camera.position, camera.position + camera.forward, camera.yfov, aspect));
    server.frame();

    const auto measure = [&](double t, double kbps) {
        // The CPU engine's workers would trace on while this measures, off the clock.
        server.refiner()->pause_background(true);
        CurvePoint p;
        p.t_s = t;
        p.kbps = kbps;
        const LightmapError e = lightmap_error(server.lightmap(), reference.lightmap, mask);
        p.relative_rmse = e.relative_rmse_noise_corrected;
        p.mean_ratio = e.mean_ratio;
        p.vct_relative_rmse = lightmap_error(server.baker().read_lightmap(), reference.lightmap, mask).relative_rmse_noise_corrected;
        const double texels = double(std::max<std::size_t>(server.refiner()->tracer().texel_count(), 1));
        p.samples_per_texel = double(server.refiner()->paths_since_reset()) / texels;
        p.open_texels = server.last_refine().open;
        log_info("refine: t ", p.t_s, " s, relative RMSE ", p.relative_rmse, " (cone tracer ", p.vct_relative_rmse, "), mean ratio ",
                 p.mean_ratio, ", ", p.samples_per_texel, " paths per texel, ", p.kbps, " kbit/s");
        server.refiner()->pause_background(false);
        return p;
    };

    std::vector<CurvePoint> curve;
    server.set_lights(full);
    double t = 0.0, next_sample = 0.0, frame_bytes = 0.0;
    std::size_t frames_sent = 0;
    bool first = true;
    auto segment = Clock::now();
    const auto period = std::chrono::microseconds(static_cast<long long>(1e6 / fps));
    auto next_frame = Clock::now();
    while (true) {
        std::this_thread::sleep_until(next_frame);
        next_frame = std::max(next_frame + period, Clock::now());
        server.frame();
        if (server.last_frame_changed() || first) {
            frame_bytes += double(encoder.encode(server.lightmap(), first).size());
            ++frames_sent;
            first = false;
        }
        const double now = t + seconds_since(segment);
        const bool done = now >= seconds || server.refiner()->converged();
        if (now >= next_sample || done) {
            const double interval = std::max(now - (curve.empty() ? 0.0 : curve.back().t_s), 1e-3);
            curve.push_back(measure(now, frame_bytes * 8.0 / 1000.0 / interval));
            frame_bytes = 0.0;
            next_sample = now + sample_s;
            t = now;
            segment = Clock::now();   // the measurement is not wall time of the system
            next_frame = Clock::now();
        }
        if (done) break;
    }
    const double refine_wall = t;
    const LightmapRefiner& refiner = *server.refiner();
    const double texels = double(std::max<std::size_t>(refiner.tracer().texel_count(), 1));
    const double paths_per_texel = double(refiner.paths_since_reset()) / texels;
    const bool converged = refiner.converged();
    const double paths_per_second_wall = double(refiner.paths_since_reset()) / std::max(refine_wall, 1e-9);
    const double gpu_paths_per_s = refiner.ms_per_path() > 0.0 ? 1000.0 / refiner.ms_per_path() : 0.0;
    const double embree_paths_per_s = reference.stats.seconds > 0.0 ? double(reference.stats.paths) / reference.stats.seconds : 0.0;

    // Camera-only walks: refinement active (a fresh light change), then off.
    nlohmann::json walk = nlohmann::json::object();
    if (walk_s > 0.0) {
        std::vector<Light> again = full;
        for (Light& l : again) l.intensity *= 0.9f;
        // Until the light change's cone tracing (fill, bounce feedback) is done:
        // the walk measures camera-only frames while refinement runs.
        const auto settle = [&](RenderServer& s) {
            s.set_lights(again);
            for (int i = 0; i < 400; ++i) {
                s.frame();
                if (i > 0 && s.last_frame().strategy == Strategy::Idle) break;
            }
        };
        settle(server);
        const WalkTimes on = camera_walk(server, camera, fps, walk_s, aspect);
        RenderServerOptions off_options = o;
        off_options.refine = false;
        RenderServer plain(scene, off_options);
        settle(plain);   // the same light change before the same walk
        const WalkTimes off = camera_walk(plain, camera, fps, walk_s, aspect);
        const double period_ms = 1000.0 / fps;
        walk = {{"seconds", walk_s},
                {"period_ms", period_ms},
                {"refine_on", {{"frames", on.frame_ms.size()}, {"max_ms", on.max()}, {"p95_ms", on.percentile(0.95)}, {"median_ms", on.percentile(0.5)}}},
                {"refine_off", {{"frames", off.frame_ms.size()}, {"max_ms", off.max()}, {"p95_ms", off.percentile(0.95)}, {"median_ms", off.percentile(0.5)}}},
                {"budget_ms", std::max(period_ms, off.max())},
                {"within_budget_plus_20_percent", on.max() <= 1.2 * std::max(period_ms, off.max())}};
        log_info("refine: camera walk, frame max ", on.max(), " ms with refinement, ", off.max(), " ms without (period ", period_ms, " ms)");
    }

    nlohmann::json points = nlohmann::json::array();
    for (const CurvePoint& p : curve)
        points.push_back({{"t_s", p.t_s}, {"relative_rmse", p.relative_rmse}, {"mean_ratio", p.mean_ratio}, {"kbps", p.kbps},
                          {"samples_per_texel", p.samples_per_texel}, {"vct_relative_rmse", p.vct_relative_rmse},
                          {"open_texels", p.open_texels}});
    auto first_below = [&](double level) -> nlohmann::json {
        for (const CurvePoint& p : curve)
            if (p.relative_rmse <= level) return p.t_s;
        return nullptr;
    };
    const nlohmann::json results = {
        {"scene", scene.source},
        {"lightmap", bake.lightmap},
        {"texels", refiner.tracer().texel_count()},
        {"triangles", refiner.tracer().triangles()},
        {"gl", context->describe()},
        {"refine_ms", refine_ms},
        {"fps", fps},
        {"target_rel_se", o.refine_options.target_rel_se},
        {"wall_seconds", refine_wall},
        {"converged", converged},
        {"paths_per_texel", paths_per_texel},
        {"engine", to_string(refiner.engine())},
        {"cpu_threads", refiner.cpu_threads()},
        {"paths_per_second_wall", paths_per_second_wall},
        {"gpu_paths_per_second", gpu_paths_per_s},
        {"embree_paths_per_second", embree_paths_per_s},
        {"embree_threads", reference.stats.threads},
        {"gpu_paths_truncated", refiner.tracer().truncated_paths()},
        {"gpu_paths_dispatched", refiner.tracer().paths_dispatched()},
        {"frames_sent", frames_sent},
        {"reference", reference_stats_json(reference.stats)},
        {"reference_noise_relative", reference.stats.rms_std_error_over_mean},
        {"vct_relative_rmse_at_0", curve.empty() ? 0.0 : curve.front().vct_relative_rmse},
        {"time_to_relative_rmse_0.10_s", first_below(0.10)},
        {"time_to_relative_rmse_0.05_s", first_below(0.05)},
        {"vct_error_measured_by_refiner", refiner.vct_rel_error()},
        {"curve", points},
        {"walk", walk},
        {"command", command}};
    std::ofstream(out / "results.json") << results.dump(2) << '\n';

    const std::string scene_name = std::filesystem::path(scene.source).stem().string();
    LinePlot error_plot{cat("relative RMSE after a light change: ", scene_name, " ", bake.lightmap, "^2"), "wall time (s)",
                        "relative RMSE (noise-corrected)", {}, true};
    Series refined{"refined (published)", {}, {}, "#1f77b4"}, vct{"cone tracer only", {}, {}, "#d62728"},
        noise{"reference noise", {}, {}, "#7f7f7f"};
    Series kbps{"stream", {}, {}, "#2ca02c"};
    for (const CurvePoint& p : curve) {
        refined.x.push_back(p.t_s);
        refined.y.push_back(std::max(p.relative_rmse, 1e-4));
        vct.x.push_back(p.t_s);
        vct.y.push_back(std::max(p.vct_relative_rmse, 1e-4));
        noise.x.push_back(p.t_s);
        noise.y.push_back(std::max(reference.stats.rms_std_error_over_mean, 1e-4));
        kbps.x.push_back(p.t_s);
        kbps.y.push_back(p.kbps);
    }
    error_plot.series = {refined, vct, noise};
    write_line_plot(error_plot, out / "refine_error.svg");
    write_line_plot_png(error_plot, out / "refine_error.png");
    LinePlot rate_plot{"stream bitrate during refinement", "wall time (s)", "kbit/s", {kbps}, false};
    write_line_plot(rate_plot, out / "refine_kbps.svg");
    write_line_plot_png(rate_plot, out / "refine_kbps.png");
    std::printf("refinement (%s engine) of %s at %d^2 for %.1f s: relative RMSE %.3f -> %.3f (cone tracer %.3f), %.1f paths per texel,\n"
                "GPU tracer %.3f M paths/s (while tracing), Embree reference %.3f M paths/s (%d threads); wrote %s\n",
                to_string(refiner.engine()), scene.source.c_str(), bake.lightmap, refine_wall, curve.empty() ? 0.0 : curve.front().relative_rmse,
                curve.empty() ? 0.0 : curve.back().relative_rmse, curve.empty() ? 0.0 : curve.back().vct_relative_rmse,
                paths_per_texel, gpu_paths_per_s * 1e-6, embree_paths_per_s * 1e-6,
                reference.stats.threads, (out / "results.json").string().c_str());
    return 0;
}

}  // namespace lc
