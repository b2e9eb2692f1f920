// lightcast bench all: the experiments of the paper (and beyond) for
// builtin:cornell and the shared scenes found under --scenes, each benchmark
// run as a child process of this binary (/proc/self/exe) into its own folder,
// then one summary.json.
#include "apps/common/cli_args.h"
#include "apps/common/experiments.h"
#include "apps/lightcast/commands.h"
#include "engine/log.h"
#include "engine/scene_loader.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

namespace lc {
namespace {

struct SceneJob {
    std::string name, spec;
    std::vector<std::string> flags;   // lights and camera
};

nlohmann::json read_json(const std::filesystem::path& p) {
    std::ifstream in(p);
    if (!in) return nullptr;
    try {
        nlohmann::json j;
        in >> j;
        return j;
    } catch (const std::exception&) {
        return nullptr;
    }
}

std::string last_lines(const std::filesystem::path& p, int n) {
    std::ifstream in(p);
    std::vector<std::string> lines;
    std::string line;
    while (std::getline(in, line)) lines.push_back(line);
    std::string out;
    for (std::size_t i = lines.size() > std::size_t(n) ? lines.size() - n : 0; i < lines.size(); ++i)
        out += "    " + lines[i] + "\n";
    return out;
}

// A point light above the centre of a closed interior, bright enough for
// about 4 lux at half the bounds' radius.
std::string interior_light(const std::string& spec) {
    const Scene s = load_scene(spec);
    const Bounds b = s.bounds();
    const glm::vec3 c = b.center() + glm::vec3(0.0f, 0.25f * (b.max.y - b.min.y), 0.0f);
    const float d = 0.5f * b.radius();
    // A centre at 0 up to float rounding prints as 0 (Sibenik's z was -9.5e-7):
    // the same light as a command typed from the docs, so the same cached reference.
    auto snap = [&](float v) { return std::abs(v) < 1e-6f * d ? 0.0f : v; };
    std::ostringstream o;
    o << "point pos=" << snap(c.x) << "," << snap(c.y) << "," << snap(c.z) << " intensity=" << 4.0f * d * d;
    return o.str();
}

// What to keep of each benchmark's results in summary.json.
nlohmann::json key_numbers(const std::string& bench, const nlohmann::json& r) {
    if (r.is_null()) return nullptr;
    if (bench == "views") {
        nlohmann::json k = {{"ssim_indirect_min", r["ssim_indirect_min"]}, {"ssim_indirect_mean", r["ssim_indirect_mean"]},
                            {"meets_paper_0_93", r["meets_target"]}, {"views", r["views"].size()}};
        if (r.contains("specular_truth_ssim_combined_min"))
            k["specular_truth_ssim_combined_min"] = r["specular_truth_ssim_combined_min"];
        return k;
    }
    if (bench == "sweep") {
        nlohmann::json def;
        for (const auto& p : r["points"])
            if (p["group"] == "default") def = p;
        return {{"pareto_front", r["pareto_front"]}, {"default", def}, {"points", r["points"].size()}};
    }
    if (bench == "vrlm")
        return {{"ratios", r["ratios"]}, {"mean_gi_gpu_ms", r["mean_gi_gpu_ms"]},
                {"full_update_gpu_ms", r["full_update_gpu_ms"]},
                {"shares", r.contains("shares") ? r["shares"] : nlohmann::json(nullptr)},
                {"idle_marked_texels", r["idle_marked_texels"]}};
    if (bench == "stream")
        return {{"lightmap_stream_kbps", r["lightmap_stream_kbps"]}, {"pixel_stream_kbps", r["pixel_stream_kbps"]},
                {"pixel_stream_size", r["pixel_stream_size"]}, {"lightmap_over_pixel", r["lightmap_over_pixel"]},
                {"lightmap_stream_steady_kbps", r["lightmap_stream_steady_kbps"]},
                {"pixel_stream_steady_kbps", r["pixel_stream_steady_kbps"]},
                {"lightmap_over_pixel_steady", r["lightmap_over_pixel_steady"]},
                {"server_time_per_frame", r["server_time_per_frame"]}};
    return nullptr;
}

}  // namespace

int run_bench_all(int argc, char** argv) {
    ArgParser args("lightcast bench all [options] --out DIR",
                   "Runs, for builtin:cornell and the scenes found under --scenes (sponza/sponza.gltf,\n"
                   "sibenik/sibenik.gltf, conference/conference.gltf), bench views (exp. 2), bench sweep\n"
                   "(speed against error), bench vrlm (exp. 3 stage shares, exp. 4 against Cloud Baking) and\n"
                   "bench stream (bandwidth against 1080p pixel streaming), each as a child process of this\n"
                   "binary into OUT/<scene>/<bench>/ (log in <bench>.log), then writes OUT/summary.json.\n"
                   "The shared scenes have no lights: Sponza gets the sun of the README examples, Sibenik and\n"
                   "Conference (closed interiors) a point light above their bounds' centre; the shared Cornell\n"
                   "box (cornell-box/CornellBox-Original.gltf) keeps its emissive quad as its only light. Experiment 1\n"
                   "(web client FPS) is measured by a separate command; summary.json points to its file.");
    args.option("--scenes", "DIR", "folder with the shared scenes (missing ones are skipped)", "")
        .option("--out", "DIR", "output folder", "bench-all")
        .flag("--quick", "tiny sizes, builtin:cornell only unless --only-scenes names more (a smoke test)")
        .option("--only-scenes", "LIST", "scene names to run (cornell,sponza,sibenik,conference,cornell-box)")
        .option("--benches", "LIST", "benchmarks to run", "views,sweep,vrlm,stream")
        .option("--lightmap", "N", "lightmap resolution of the shared scenes", "512")
        .option("--cornell-lightmap", "N", "lightmap resolution of builtin:cornell", "512")
        .option("--sweep-lightmaps", "LIST", "lightmap resolutions of the shared scenes' sweep", "256,512")
        .option("--cornell-sweep-lightmaps", "LIST", "lightmap resolutions of the Cornell sweep", "256,512,1024")
        .option("--spp", "N", "reference paths per texel, the minimum of the converged references (sweep)", "128")
        .option("--specular-paths", "N", "views: paths per pixel of the specular part's path-traced truth (bench\n"
                "views --specular-paths; 0 = off)", "0")
        .option("--web-fps", "FILE", "where experiment 1's numbers are written by the web benchmark",
                "docs/results/web_fps.json")
        .option("--gl", "egl|osmesa|glfw", "GL backend passed on", "egl");
    if (!args.parse(argc, argv, 2)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    const bool quick = args.has("--quick");
    const std::filesystem::path out = args.require("--out");
    std::filesystem::create_directories(out);
    const std::string gl = args.require("--gl");

    std::vector<SceneJob> jobs{{"cornell", "builtin:cornell", {}}};
    if (auto dir = args.get("--scenes"); dir && !dir->empty()) {
        const std::filesystem::path d = *dir;
        if (std::filesystem::exists(d / "sponza/sponza.gltf"))
            jobs.push_back({"sponza", (d / "sponza/sponza.gltf").string(),
                            {"--light", "directional dir=0.2,-1,0.3 intensity=4", "--no-default-light", "--look-at",
                             "-1100,250,-50,800,450,50", "--fov", "60"}});
        for (const char* name : {"sibenik", "conference"}) {
            const std::filesystem::path p = d / name / (std::string(name) + ".gltf");
            if (std::filesystem::exists(p)) jobs.push_back({name, p.string(), {}});
        }
        // Lit only by its emissive ceiling quad: the test of emitters as the only light.
        if (const std::filesystem::path p = d / "cornell-box/CornellBox-Original.gltf"; std::filesystem::exists(p))
            jobs.push_back({"cornell-box", p.string(), {"--no-default-light"}});
    }
    std::vector<std::string> only = quick ? std::vector<std::string>{"cornell"} : std::vector<std::string>{};
    if (auto o = args.get("--only-scenes")) only = comma_items(*o);
    if (!only.empty())
        std::erase_if(jobs, [&](const SceneJob& j) { return std::find(only.begin(), only.end(), j.name) == only.end(); });
    const std::vector<std::string> benches = comma_items(args.require("--benches"));
    for (const std::string& b : benches)
        if (b != "views" && b != "sweep" && b != "vrlm" && b != "stream")
            throw UsageError("--benches: unknown benchmark '" + b + "' (views, sweep, vrlm, stream)");

    const int specular_paths = parse_int("--specular-paths", args.require("--specular-paths"), 0, 1 << 20);
    nlohmann::json summary;
    summary["quick"] = quick;
    summary["scenes"] = nlohmann::json::object();
    // Scenes of an earlier run into the same folder stay (a run of some scenes adds to them).
    if (const nlohmann::json old = read_json(out / "summary.json"); old.is_object() && old.contains("scenes"))
        summary["scenes"] = old["scenes"];
    const auto t_all = std::chrono::steady_clock::now();
    int failures = 0, step = 0;
    const int steps = static_cast<int>(jobs.size() * benches.size());
    for (SceneJob& job : jobs) {
        if (job.name == "sibenik" || job.name == "conference") {
            job.flags = {"--light", interior_light(job.spec), "--no-default-light"};
            log_info("bench all: ", job.name, ": ", job.flags[1]);
        }
        const bool cornell = job.name == "cornell";
        const std::string lm = quick ? "64" : args.require(cornell ? "--cornell-lightmap" : "--lightmap");
        nlohmann::json scene_summary = summary["scenes"].contains(job.name) ? summary["scenes"][job.name] : nlohmann::json::object();
        scene_summary["scene"] = job.spec;
        scene_summary["flags"] = job.flags;
        for (const std::string& bench : benches) {
            ++step;
            const std::filesystem::path dir = out / job.name / bench;
            std::vector<std::string> a{"bench", bench, "--scene", job.spec, "--gl", gl, "--out", dir.string()};
            a.insert(a.end(), job.flags.begin(), job.flags.end());
            auto add = [&](std::initializer_list<std::string> more) { a.insert(a.end(), more); };
            if (bench == "views") {
                if (quick) add({"--lightmap", lm, "--voxels", "32", "--views", "5", "--size", "64x36"});
                else add({"--lightmap", lm, "--views", "6", "--size", "480x270"});
                if (specular_paths > 0) add({"--specular-paths", std::to_string(specular_paths)});
            } else if (bench == "sweep") {
                if (quick)
                    add({"--lightmap", lm, "--voxels", "16,32", "--default-voxels", "32", "--cones", "4,6", "--bounces",
                         "1,2", "--cone-steps", "1", "--lightmaps", "32,64", "--crf", "18,30", "--spp", "8", "--target-rel-se", "0",
                         "--no-reference-cache", "--max-bounces", "4", "--frames", "1", "--size", "64x36"});
                else
                    add({"--lightmap", lm, "--lightmaps",
                         args.require(cornell ? "--cornell-sweep-lightmaps" : "--sweep-lightmaps"), "--spp",
                         args.require("--spp"), "--frames", "3", "--size", "480x270"});
            } else if (bench == "vrlm") {
                if (quick)
                    add({"--lightmap", lm, "--voxels", "32", "--client-size", "96x54", "--move-frames", "4",
                         "--idle-frames", "2", "--share-frames", "8", "--fill-rows", "32"});
                else
                    add({"--lightmap", lm, "--client-size", "480x270", "--move-frames", "20", "--idle-frames", "5",
                         "--share-frames", cornell ? "120" : "60", "--fill-rows", "128"});
            } else {
                if (quick)
                    add({"--lightmap", lm, "--voxels", "32", "--move-frames", "4", "--idle-frames", "2", "--clients",
                         "1", "--client-size", "96x54"});
                else
                    add({"--lightmap", lm, "--move-frames", "40", "--idle-frames", "30", "--clients", "1,8",
                         "--client-size", "1920x1080"});
            }
            std::filesystem::create_directories(dir);
            std::string cmd = shell_quote(std::filesystem::read_symlink("/proc/self/exe").string());
            std::string shown = "lightcast";
            for (const std::string& s : a) {
                cmd += " " + shell_quote(s);
                shown += " " + shell_quote(s);
            }
            const std::filesystem::path log = out / job.name / (bench + ".log");
            cmd += " > " + shell_quote(log.string()) + " 2>&1";
            std::printf("[%d/%d] %s: bench %s ...\n", step, steps, job.name.c_str(), bench.c_str());
            std::fflush(stdout);
            const auto t0 = std::chrono::steady_clock::now();
            const int status = std::system(cmd.c_str());
            const int rc = status == -1 ? -1 : (WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status));
            const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            const char* file = bench == "views" ? "views.json" : bench == "sweep" ? "sweep.json" : "results.json";
            const nlohmann::json r = read_json(dir / file);
            std::printf("[%d/%d] %s: bench %s %s in %.0f s\n%s", step, steps, job.name.c_str(), bench.c_str(),
                        rc == 0 ? "done" : "FAILED", seconds, last_lines(log, rc == 0 ? 2 : 8).c_str());
            std::fflush(stdout);
            if (rc != 0) ++failures;
            scene_summary[bench] = {{"command", shown}, {"exit_status", rc}, {"seconds", seconds},
                                    {"results", (dir / file).string()}, {"log", log.string()},
                                    {"key_numbers", key_numbers(bench, r)}};
            summary["scenes"][job.name] = scene_summary;
            std::ofstream(out / "summary.json") << summary.dump(2) << '\n';   // after every step
        }
    }
    const std::string web = args.require("--web-fps");
    summary["web_fps"] = {
        {"experiment", "1: web client FPS while streaming (paper: 30-45 FPS on a GTX 1050)"},
        {"source", web},
        {"present", std::filesystem::exists(web)},
        {"produced_by", "the web client benchmark in headless Chromium (a separate command, not run by bench all)"},
        {"results", std::filesystem::exists(web) ? read_json(web) : nlohmann::json(nullptr)}};
    summary["failures"] = failures;
    summary["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_all).count();
    std::ofstream(out / "summary.json") << summary.dump(2) << '\n';
    std::printf("bench all: %d of %d benchmarks succeeded in %.0f s; wrote %s/summary.json\n", steps - failures, steps,
                summary["seconds"].get<double>(), out.c_str());
    return failures ? 1 : 0;
}

}  // namespace lc
