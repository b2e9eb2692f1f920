// lightcast bench vrlm: ours against the Cloud Baking baseline over the same
// session (paper figures 10 and 11), plus cost against marked texels.
#include "apps/common/cli_args.h"
#include "apps/common/gi_setup.h"
#include "apps/common/progress.h"
#include "apps/common/scene_setup.h"
#include "apps/common/session.h"
#include "apps/common/stage_groups.h"
#include "apps/common/svg_plot.h"
#include "apps/lightcast/commands.h"
#include "engine/gpu_scene.h"
#include "engine/light_set.h"
#include "engine/log.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

namespace lc {
namespace {

struct Phases {
    int move_begin, move_end;      // camera moving, lights still: [begin, end)
    int change_begin, change_end;  // the light change and its fill
    int idle_begin, idle_end;      // nothing changes
};

// The walkthrough with its phases: the still part lasts until the fill is done and `idle` frames more.
SessionScript vrlm_script(const Scene& scene, const Camera& start, int move, int fill_frames, int idle, Phases& phases) {
    SessionScript s = move_then_light_change(scene, start, move, 1 + fill_frames + idle);
    phases = {1, move + 1, move + 1, move + 2 + fill_frames, move + 2 + fill_frames, move + 2 + fill_frames + idle};
    return s;
}

double mean_gpu(const SessionResult& r, int begin, int end) {
    double sum = 0.0;
    int n = 0;
    for (int f = begin; f < end && f < static_cast<int>(r.rows.size()); ++f, ++n) sum += r.rows[f].gi_gpu_ms();
    return n ? sum / n : 0.0;
}

Series frame_series(const SessionResult& r, const std::string& name, const char* color, bool gpu) {
    Series s;
    s.name = name;
    s.color = color;
    for (const FrameRow& row : r.rows) {
        s.x.push_back(row.frame);
        s.y.push_back(std::max(gpu ? row.gi_gpu_ms() : row.gi_cpu_ms(), 1e-3));
    }
    return s;
}

// The paper's groups for figure 10, which has no encode or other bar: those
// stages count as dilate, the last of the texel passes.
std::string figure_group(const std::string& stage) {
    const std::string group = stage_group(stage);
    return group == "encode" || group == "other" ? "dilate" : group;
}

}  // namespace

int run_bench_stream(int argc, char** argv);
int run_bench_error(int argc, char** argv);
int run_bench_sweep(int argc, char** argv);
int run_bench_views(int argc, char** argv);
int run_bench_all(int argc, char** argv);
int run_bench_web(int argc, char** argv);
int run_bench_soak(int argc, char** argv);
int run_bench_refine(int argc, char** argv);
int run_bench_pixel(int argc, char** argv);

int run_bench(int argc, char** argv) {
    if (argc >= 2 && std::strcmp(argv[1], "stream") == 0) return run_bench_stream(argc, argv);
    if (argc >= 2 && std::strcmp(argv[1], "error") == 0) return run_bench_error(argc, argv);
    if (argc >= 2 && std::strcmp(argv[1], "sweep") == 0) return run_bench_sweep(argc, argv);
    if (argc >= 2 && std::strcmp(argv[1], "views") == 0) return run_bench_views(argc, argv);
    if (argc >= 2 && std::strcmp(argv[1], "all") == 0) return run_bench_all(argc, argv);
    if (argc >= 2 && std::strcmp(argv[1], "web") == 0) return run_bench_web(argc, argv);
    if (argc >= 2 && std::strcmp(argv[1], "soak") == 0) return run_bench_soak(argc, argv);
    if (argc >= 2 && std::strcmp(argv[1], "refine") == 0) return run_bench_refine(argc, argv);
    if (argc >= 2 && std::strcmp(argv[1], "pixel") == 0) return run_bench_pixel(argc, argv);
    if (argc < 2 || std::strcmp(argv[1], "vrlm") != 0) {
        if (argc >= 2 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h"))) {
            std::puts("usage: lightcast bench vrlm|stream|error|sweep|views|web|soak|refine|pixel|all [options]\n\nbenchmarks:\n"
                      "  vrlm     VRLM against the Cloud Baking baseline (see 'lightcast bench vrlm --help')\n"
                      "  stream   lightmap stream bitrate against 1080p pixel streaming, server time with\n"
                      "           1, 8 and 32 clients (see 'lightcast bench stream --help')\n"
                      "  error    a lightmap against the path-traced reference (see 'lightcast bench error --help')\n"
                      "  sweep    speed against error: sweeps of voxels, cones, bounces, lightmap size, CRF\n"
                      "           against the reference, with the Pareto front (see 'lightcast bench sweep --help')\n"
                      "  web      the web client's frame time with lightmap sampling on/off (paper exp. 1)\n"
                      "  views    SSIM of lightmap GI against per-pixel cones at several views (paper exp. 2)\n"
                      "  soak     a real server under churning, misbehaving clients: RSS, frame time, close\n"
                      "           codes, SIGTERM (see 'lightcast bench soak --help')\n"
                      "  refine   error over wall time while the server refines by path tracing after a light\n"
                      "           change, with the stream's bitrate (see 'lightcast bench refine --help')\n"
                      "  pixel    the per-pixel cone tracer's frame time with and without the depth pre-pass\n"
                      "           (see 'lightcast bench pixel --help')\n"
                      "  all      every experiment on builtin:cornell and the shared scenes, with summary.json");
            return 0;
        }
        throw UsageError("expected a benchmark name: vrlm, stream, error, sweep, views, web, soak, refine or all (see lightcast bench --help)");
    }
    ArgParser args("lightcast bench vrlm [options] --out DIR",
                   "Runs ours (VRLM + update strategies) and the Cloud Baking baseline over the same session:\n"
                   "the camera moving with lights still, then a light change and its fill, then idle frames.\n"
                   "Writes results.json, frames CSVs and SVG plots (per-frame CPU/GPU time: paper figure 11;\n"
                   "per-stage shares: figure 10; GI time against marked texels) and prints the ratios of\n"
                   "ours to the baseline's GI GPU time. Scenes: builtin:cornell or any glTF, e.g. the shared\n"
                   "scenes in ../shared/scenes/.");
    add_scene_options(args);
    add_gl_option(args);
    add_camera_options(args);
    add_gi_options(args);
    add_session_options(args);
    args.option("--move-frames", "N", "frames of camera motion with lights still", "100")
        .option("--idle-frames", "N", "frames of stillness after the fill", "20")
        .option("--share-frames", "N", "frames of the per-stage share run (paper: 600)", "600")
        .option("--out", "DIR", "output folder", "bench-vrlm");
    if (!args.parse(argc, argv, 2)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    SessionOptions options = session_options_from_args(args);
    const int move = parse_int("--move-frames", args.require("--move-frames"), 2, 100000);
    const int idle = parse_int("--idle-frames", args.require("--idle-frames"), 1, 100000);
    const int share_frames = parse_int("--share-frames", args.require("--share-frames"), 0, 100000);
    const std::filesystem::path out = args.require("--out");
    std::filesystem::create_directories(out);

    Scene scene = load_scene_from_args(args);
    const Camera start = camera_from_args(args, scene);
    atlas_for_lightmap(scene, options.bake.lightmap);
    auto context = create_context_from_args(args);

    // After a light change the fill sweeps the lightmap once per bounce (the
    // server feeds bounces back one fill at a time, gi/update_scheduler.h).
    const int fill_frames = (options.bake.lightmap + options.fill_rows_per_frame - 1) / options.fill_rows_per_frame *
                            options.bake.bounces;
    Phases ph{};
    const SessionScript script = vrlm_script(scene, start, move, fill_frames, idle, ph);
    auto progress_of = [](const char* what) {
        return [what](int done, int total) {
            if (done % 25 == 0 || done == total) log_info("bench vrlm: ", what, " frame ", done, " of ", total);
        };
    };
    options.mode = SessionMode::Vrlm;
    const SessionResult ours = run_session(scene, script, options, progress_of("ours"));
    options.mode = SessionMode::CloudBaking;
    const SessionResult base = run_session(scene, script, options, progress_of("cloud baking"));
    write_session_csv(ours, out / "frames_vrlm.csv");
    write_session_csv(base, out / "frames_cloud_baking.csv");

    const double full_update = ours.rows.front().gi_gpu_ms();
    nlohmann::json results;
    results["scene"] = scene.source;
    results["gl"] = context->describe();
    results["lightmap"] = options.bake.lightmap;
    results["voxels"] = options.bake.voxels;
    results["client_size"] = {options.client_width, options.client_height};
    results["valid_texels"] = ours.valid_texels;
    results["phases"] = {{"camera_only", {ph.move_begin, ph.move_end}},
                         {"light_change", {ph.change_begin, ph.change_end}},
                         {"idle", {ph.idle_begin, ph.idle_end}}};
    results["full_update_gpu_ms"] = full_update;
    const double r_cam = mean_gpu(ours, ph.move_begin, ph.move_end) / mean_gpu(base, ph.move_begin, ph.move_end);
    const double r_light = mean_gpu(ours, ph.change_begin, ph.change_end) / mean_gpu(base, ph.change_begin, ph.change_end);
    const double r_idle = mean_gpu(ours, ph.idle_begin, ph.idle_end) / mean_gpu(base, ph.idle_begin, ph.idle_end);
    results["ratios"] = {{"camera_only", r_cam}, {"light_change", r_light}, {"idle", r_idle}};
    results["mean_gi_gpu_ms"] = {
        {"ours", {{"camera_only", mean_gpu(ours, ph.move_begin, ph.move_end)},
                  {"light_change", mean_gpu(ours, ph.change_begin, ph.change_end)},
                  {"idle", mean_gpu(ours, ph.idle_begin, ph.idle_end)}}},
        {"cloud_baking", {{"camera_only", mean_gpu(base, ph.move_begin, ph.move_end)},
                          {"light_change", mean_gpu(base, ph.change_begin, ph.change_end)},
                          {"idle", mean_gpu(base, ph.idle_begin, ph.idle_end)}}}};
    double idle_marked = 0.0;
    for (int f = ph.idle_begin; f < ph.idle_end; ++f) idle_marked += ours.rows[f].marked;
    results["idle_marked_texels"] = idle_marked / (ph.idle_end - ph.idle_begin);
    results["idle_vs_full_update"] = mean_gpu(ours, ph.idle_begin, ph.idle_end) / full_update;

    // Figure 11: per-frame GI time, ours and the baseline.
    for (bool gpu : {true, false}) {
        LinePlot p;
        p.title = cat(gpu ? "GI GPU" : "GI CPU", " time per frame: ", scene.source);
        p.x_label = "frame (camera moves 1-" + std::to_string(ph.move_end - 1) + ", light change at " +
                    std::to_string(ph.change_begin) + ", then still)";
        p.y_label = gpu ? "GPU ms (log)" : "CPU ms (log)";
        p.log_y = true;
        p.series = {frame_series(ours, "ours (VRLM)", "#1f77b4", gpu), frame_series(base, "Cloud Baking", "#d62728", gpu)};
        write_line_plot(p, out / (gpu ? "fig11_gpu_per_frame.svg" : "fig11_cpu_per_frame.svg"));
    }

    // Cost against the marked fraction: diffuse fills of growing row bands.
    {
        GpuScene gpu(scene);
        LightSet lights;
        lights.update(gpu, scene.lights);
        LightmapBaker baker(gpu, lights, options.bake);
        baker.bake();
        Series measured;
        measured.name = "measured";
        measured.points = true;
        nlohmann::json points = nlohmann::json::array();
        const int n = options.bake.lightmap;
        double full_diffuse = 0.0;
        std::vector<std::pair<double, double>> xy;
        for (double f : {1.0, 0.5, 0.25, 0.125, 0.0625, 0.0}) {
            FramePlan plan;
            plan.strategy = Strategy::Fill;
            plan.stale_all = true;
            plan.fill_row_begin = 0;
            plan.fill_row_end = static_cast<int>(std::lround(f * n));
            const FrameStats s = baker.run_frame(plan, {});
            double ms = 0.0;
            for (const auto& [name, t] : s.stages) ms += t.gpu_ms;
            if (f == 1.0) full_diffuse = ms;
            const double fraction = double(s.marked) / std::max<std::size_t>(ours.valid_texels, 1);
            xy.emplace_back(fraction, ms);
            points.push_back({{"rows_fraction", f}, {"marked_fraction", fraction}, {"gi_gpu_ms", ms},
                              {"relative_to_full", ms / full_diffuse}});
            measured.x.push_back(fraction);
            measured.y.push_back(ms);
        }
        double sx = 0, sy = 0, sxx = 0, sxy = 0;
        for (auto [x, y] : xy) { sx += x; sy += y; sxx += x * x; sxy += x * y; }
        const double m = double(xy.size());
        const double slope = (m * sxy - sx * sy) / std::max(m * sxx - sx * sx, 1e-12);
        const double intercept = (sy - slope * sx) / m;
        bool within = true;
        for (auto [x, y] : xy) within = within && y / full_diffuse <= x + 0.05;
        results["cost_vs_marked"] = {{"points", points}, {"fit", {{"intercept_ms", intercept}, {"slope_ms", slope}}},
                                     {"full_diffuse_gpu_ms", full_diffuse}, {"within_f_plus_5_percent", within}};
        Series fit;
        fit.name = cat("fit: ", intercept, " + ", slope, " f ms");
        fit.color = "#2ca02c";
        fit.x = {0.0, 1.0};
        fit.y = {intercept, intercept + slope};
        LinePlot p;
        p.title = "GI GPU time against marked texels: " + scene.source;
        p.x_label = "marked fraction of valid texels (diffuse)";
        p.y_label = "GPU ms";
        p.series = {measured, fit};
        write_line_plot(p, out / "cost_vs_marked.svg");
    }

    // Figure 10: per-stage shares over a longer interactive session.
    if (share_frames > 0) {
        SessionScript s;
        s.fps = 30.0;
        s.aspect = 16.0f / 9.0f;
        s.frames = share_frames;
        const float r = scene.bounds().radius();
        const glm::vec3 right = glm::normalize(glm::cross(start.forward, start.up));
        const glm::vec3 target = start.position + start.forward * r;
        for (int k = 0; k <= 4; ++k) {
            const float side = (k % 2 ? 0.1f : -0.1f) * r;
            s.poses.push_back(pose_looking_at(k * share_frames / 4.0 / s.fps, start.position + right * side,
                                              target - right * side * 2.0f, start.yfov, s.aspect));
        }
        for (int k = 1; k < 4; ++k) {   // a light change every quarter
            LightEvent e;
            e.time = (k * share_frames / 4 + 0.5) / s.fps;
            e.light = 0;
            e.intensity = scene.lights.front().intensity * (1.0f + 0.1f * k);
            s.events.push_back(e);
        }
        options.mode = SessionMode::Vrlm;
        const SessionResult run = run_session(scene, s, options, progress_of("share"));
        write_session_csv(run, out / "frames_share.csv");
        std::map<std::string, double> cpu, gpu;
        for (std::size_t f = 1; f < run.rows.size(); ++f)   // frame 0 is the scene load
            for (const auto& [name, t] : run.rows[f].stages) {
                cpu[figure_group(name)] += t.cpu_ms;
                gpu[figure_group(name)] += t.gpu_ms;
            }
        ShareBars bars;
        bars.title = cat("Per-stage share over ", share_frames, " frames: ", scene.source);
        bars.groups = {"CPU", "GPU"};
        nlohmann::json shares;
        for (auto* m : {&cpu, &gpu}) {
            double total = 0.0;
            for (auto& [k, v] : *m) total += v;
            std::vector<Share> row;
            for (auto& [k, v] : *m) {
                row.push_back({k, v});
                shares[m == &cpu ? "cpu" : "gpu"][k] = total > 0 ? v / total : 0.0;
            }
            bars.shares.push_back(row);
        }
        results["shares"] = shares;
        results["share_frames"] = share_frames;
        write_share_bars(bars, out / "fig10_stage_shares.svg");
    }
    std::ofstream(out / "results.json") << results.dump(2) << '\n';
    std::printf("ours / Cloud Baking GI GPU time: camera only %.4f, light change %.4f, idle %.4f\n", r_cam, r_light,
                r_idle);
    std::printf("idle marked texels %.0f, idle GI time %.4f %% of a full update; wrote %s/results.json\n",
                results["idle_marked_texels"].get<double>(), 100.0 * results["idle_vs_full_update"].get<double>(),
                out.c_str());
    return 0;
}

}  // namespace lc
