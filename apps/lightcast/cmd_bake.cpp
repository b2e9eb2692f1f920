// lightcast bake: the whole lightmap (the "scene load" strategy) to EXR.
#include "apps/common/cli_args.h"
#include "apps/common/gi_setup.h"
#include "apps/common/progress.h"
#include "apps/common/scene_setup.h"
#include "apps/lightcast/commands.h"
#include "engine/gltf_writer.h"
#include "engine/gpu_scene.h"
#include "engine/light_set.h"
#include "engine/log.h"
#include "gi/reference_cache.h"
#include "gi/reference_tracer.h"

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <fstream>

namespace lc {
namespace {

// RGB | A side by side, display-encoded, for looking at a lightmap.
FloatImage preview_of(const FloatImage& lm) {
    FloatImage p;
    p.width = lm.width * 2;
    p.height = lm.height;
    p.rgba.assign(static_cast<std::size_t>(p.width) * p.height * 4, 1.0f);
    for (int y = 0; y < lm.height; ++y)
        for (int x = 0; x < lm.width; ++x) {
            const float* src = lm.at(x, y);
            float* rgb = p.at(x, y);
            float* a = p.at(x + lm.width, y);
            for (int c = 0; c < 3; ++c) {
                rgb[c] = src[c];
                a[c] = src[3];
            }
        }
    return p;
}

void write_report(const ArgParser& args, const nlohmann::json& report) {
    if (auto path = args.get("--stats")) {
        std::ofstream f(*path);
        f << report.dump(2) << '\n';
        if (!f) throw std::runtime_error(*path + ": cannot write");
    }
}

std::uint64_t parse_seed(const std::string& seed) {
    try {
        std::size_t used = 0;
        const std::uint64_t value = std::stoull(seed, &used);
        if (used != seed.size() || seed.find('-') != std::string::npos) throw std::invalid_argument(seed);
        return value;
    } catch (const std::exception&) {
        throw UsageError("--seed " + seed + ": expected a non-negative integer");
    }
}

ReferenceOptions reference_options_from_args(const ArgParser& args, int lightmap) {
    ReferenceOptions ref;
    ref.lightmap = lightmap;
    ref.spp = parse_int("--spp", args.require("--spp"), 1, 1 << 20);
    ref.max_bounces = parse_int("--max-bounces", args.require("--max-bounces"), 1, 1000);
    ref.threads = parse_int("--threads", args.require("--threads"), 0, 1024);
    ref.seed = parse_seed(args.require("--seed"));
    if (auto target = args.get("--target-rel-se")) {
        ref.target_rel_se = parse_float("--target-rel-se", *target);
        if (!(ref.target_rel_se > 0.0)) throw UsageError("--target-rel-se must be > 0");
        ref.max_spp = parse_int("--max-spp", args.require("--max-spp"), ref.spp, 1 << 24);
    }
    return ref;
}

// --reference: the CPU path-traced ground truth, atlased exactly as the
// normal bake atlases (same scene loading, lights and atlas call), so both
// EXRs are texel-aligned. Needs no GL context.
int run_reference_bake(const ArgParser& args, const std::string& out, int lightmap, float exposure) {
    ReferenceOptions ref = reference_options_from_args(args, lightmap);
    Scene scene = load_scene_from_args(args);
    const AtlasStats atlas = atlas_for_lightmap(scene, lightmap);
    if (auto path = args.get("--atlas-out")) write_gltf(scene, *path);
    ProgressReporter progress("reference");
    ref.progress = [&](const std::string& stage, float done) { progress(stage, done); };
    const ReferenceResult result = acquire_reference(
        scene, ref, reference_cache_dir(args.has("--no-reference-cache"), args.get("--reference-cache")));
    write_image(out, result.lightmap);
    // The surface classes beside it, for 'bench error' (OUT.classes.png).
    write_class_map(class_map_path(out), result.classes, result.lightmap.width);
    if (auto preview = args.get("--preview")) {
        FloatImage shown = result.lightmap;   // A = -1 off the surface: show it as 0
        for (std::size_t i = 3; i < shown.rgba.size(); i += 4) shown.rgba[i] = std::max(shown.rgba[i], 0.0f);
        write_image(*preview, preview_of(shown), exposure);
    }

    const ReferenceStats& s = result.stats;
    nlohmann::json report = reference_stats_json(s);
    report["mode"] = "reference";
    report["roulette_from_bounce"] = ref.roulette_from;
    report["alpha"] = "standard error of the RGB luminance; -1 where no value (no surface or buried)";
    report["atlas"] = atlas_stats_json(atlas);
    report["scene"] = scene.source;
    write_report(args, report);
    std::printf("wrote %s (%dx%d reference, %zu valid texels, %d spp (min %d, mean %.0f, max %d), up to %d bounces, "
                "%.1f s, mean relative standard error %.4f, rms SE / mean %.4f)\n",
                out.c_str(), s.lightmap, s.lightmap, s.valid_texels, s.spp, s.spp_min, s.spp_mean, s.spp_max,
                s.max_bounces, s.seconds, s.mean_relative_std_error, s.rms_std_error_over_mean);
    if (s.texels_above_target)
        std::printf("%zu texels (%.1f %%) ended above the target, most of them at --max-spp %d; they hold %.0f %% of the "
                    "mean relative standard error (a higher --max-spp brings it down)\n",
                    s.texels_above_target, 100.0 * double(s.texels_above_target) / double(std::max<std::size_t>(s.valid_texels, 1)),
                    s.max_spp, 100.0 * s.above_target_share);
    return 0;
}

}  // namespace

int run_bake(int argc, char** argv) {
    ArgParser args("lightcast bake [options] --out LM.exr",
                   "Computes the whole lightmap with texture-space voxel cone tracing: TSG, voxelization,\n"
                   "light injection, mips, diffuse cones (RGB = irradiance / pi) and one specular cone\n"
                   "for the chosen camera (A = luminance), extra bounces, dilation. Writes RGBA float EXR\n"
                   "in TEXCOORD_1 layout (first row = v 0).\n"
                   "With --reference it computes the ground truth instead, on the CPU (no GL): Monte Carlo path\n"
                   "tracing (Embree) of the same RGB (indirect irradiance / pi: emission and reflected light\n"
                   "of other surfaces, no direct punctual light), many bounces with Russian roulette after 3,\n"
                   "next-event estimation to the punctual lights and the emissive triangles (MIS);\n"
                   "A = the standard error of each texel's luminance, -1 where a texel has no value. The\n"
                   "scene is atlased as for the normal bake, so the two EXRs are texel-aligned; --voxels,\n"
                   "--cones, --bounces and the camera flags do not apply. References are cached (see\n"
                   "--reference-cache). See docs/reference.md.");
    add_scene_options(args);
    add_gl_option(args);
    add_camera_options(args);
    add_gi_options(args);
    add_refine_options(args);
    args.option("--refine-seconds", "T",
                "after the cone-traced bake, T seconds (wall clock) of path tracing of every texel (--refine-engine);\n"
                "RGB becomes the inverse-variance blend of both, converging to the path-traced answer, and with\n"
                "--specular directional the gradient u is refined the same way\n"
                "(0 = none; texels stop at --refine-target-se). See docs/refinement.md", "0")
        .option("--out", "LM.exr", "the lightmap (RGBA float EXR)")
        .option("--direction-out", "U.exr", "--specular directional: the gradient texture (xyz = u; default: LM.direction.exr\n"
                "beside --out; render --direction-in reads it)")
        .option("--preview", "LM.png", "RGB and A side by side, display-encoded")
        .option("--exposure", "EV", "exposure of the preview in stops", "0")
        .option("--stats", "stats.json", "sizes, NaN count and per-stage CPU/GPU milliseconds")
        .option("--atlas-out", "OUT.gltf", "also write the atlased scene the lightmap belongs to")
        .flag("--reference", "path-traced ground truth on the CPU instead of cone tracing")
        .option("--spp", "N",
                "--reference: paths per texel, the minimum with --target-rel-se (noise falls as 1/sqrt(N));\n"
                "batches of k x k stratified paths, k^2 <= N / 8", "64")
        .option("--target-rel-se", "X",
                "--reference: more paths per texel until SE / max(Y, 1 % of the mean Y) <= X (or --max-spp)")
        .option("--max-spp", "N", "--reference: with --target-rel-se, the most paths per texel (texels lit only through\n"
                "rare paths need many: docs/reference.md)", std::to_string(kDefaultReferenceMaxSpp))
        .option("--reference-cache", "DIR",
                "--reference: cache folder (default $LIGHTCAST_CACHE_DIR, else $XDG_CACHE_HOME/lightcast/references,\n"
                "else ~/.cache/lightcast/references)")
        .flag("--no-reference-cache", "--reference: always trace, store nothing")
        .option("--max-bounces", "B", "--reference: surface hits per path (1 = what --bounces 1 computes)", "16")
        .option("--seed", "S", "--reference: random seed (same seed, same output)", "1")
        .option("--threads", "T", "--reference: worker threads (0 = one per core)", "0");
    if (!args.parse(argc, argv)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    const std::string out = args.require("--out");
    BakeOptions bake = bake_options_from_args(args);
    const float exposure = parse_float("--exposure", args.require("--exposure"));
    if (args.has("--reference")) return run_reference_bake(args, out, bake.lightmap, exposure);
    const double refine_seconds = parse_float("--refine-seconds", args.require("--refine-seconds"));
    if (!(refine_seconds >= 0.0 && refine_seconds <= 1e6)) throw UsageError("--refine-seconds must be in [0, 1e6]");
    RefineOptions ro = refine_options_from_args(args);   // checked before the bake, not after it

    Scene scene = load_scene_from_args(args);
    const Camera camera = camera_from_args(args, scene);
    bake.camera_position = camera.position;
    const AtlasStats atlas = atlas_for_lightmap(scene, bake.lightmap);
    if (auto path = args.get("--atlas-out")) write_gltf(scene, *path);

    auto context = create_context_from_args(args);

    GpuScene gpu_scene(scene);
    LightSet lights;
    lights.update(gpu_scene, scene.lights);
    LightmapBaker baker(gpu_scene, lights, bake);
    ProgressReporter progress("bake");
    const BakeStats stats = baker.bake([&](const std::string& stage, float done) { progress(stage, done); });
    FloatImage lightmap = baker.read_lightmap();
    FloatImage direction;   // directional: the refined gradient when refined, else the cone tracer's
    nlohmann::json refine_report;
    if (refine_seconds > 0.0) {
        // Nothing else runs here: the CPU engine may take every core.
        if (ro.cpu_threads == 0) ro.cpu_threads = int(std::max(1u, std::thread::hardware_concurrency()));
        LightmapRefiner refiner(scene, bake.lightmap, ro);
        const auto start = std::chrono::steady_clock::now();
        const auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
        RefineStats rs;
        ProgressReporter refine_progress("refine");
        const GLuint vct_direction = baker.directional() ? baker.direction() : 0;
        refiner.resolve(baker.tsg(), baker.lightmap(), baker.buried(), {}, nullptr, vct_direction);   // measures the floor
        while (seconds() < refine_seconds) {
            rs = refiner.refine(lights, std::min(250.0, 1000.0 * (refine_seconds - seconds())));
            if (rs.converged) break;
            refine_progress("trace", float(seconds() / refine_seconds));
            if (refiner.engine() == RefineEngine::Cpu)   // the worker traces in the background
                std::this_thread::sleep_for(std::chrono::milliseconds(
                    static_cast<long long>(std::clamp(1000.0 * (refine_seconds - seconds()), 0.0, 100.0))));
        }
        if (refiner.engine() == RefineEngine::Cpu) rs = refiner.refine(lights, 1.0);   // its last sums
        refiner.resolve(baker.tsg(), baker.lightmap(), baker.buried(), {}, nullptr, vct_direction);
        lightmap = baker.read_texture(refiner.output());
        if (vct_direction) direction = baker.read_texture(refiner.direction_output());   // before the refiner goes
        const double texels = double(std::max<std::size_t>(refiner.tracer().texel_count(), 1));
        refine_report = {{"seconds", seconds()},
                         {"paths", refiner.paths_since_reset()},
                         {"paths_per_texel", double(refiner.paths_since_reset()) / texels},
                         {"converged", refiner.converged()},
                         {"open_texels", rs.open},
                         {"paths_per_second", double(refiner.paths_since_reset()) / std::max(seconds(), 1e-9)},
                         {"vct_relative_error_measured", refiner.vct_rel_error()},
                         {"vct_worth_paths", refiner.vct_paths()},
                         {"vct_direction_error_measured", refiner.vct_direction_error()},
                         {"vct_direction_worth_paths", refiner.vct_direction_paths()},
                         {"target_rel_se", ro.target_rel_se},
                         {"engine", to_string(refiner.engine())},
                         {"cpu_threads", refiner.cpu_threads()}};
        std::printf("refined for %.1f s (%s engine): %.1f paths per texel (%.2f M paths/s), %s\n", seconds(),
                    to_string(refiner.engine()),
                    double(refiner.paths_since_reset()) / texels, double(refiner.paths_since_reset()) / seconds() * 1e-6,
                    refiner.converged() ? "converged" : cat(rs.open, " texels still open").c_str());
    }
    write_image(out, lightmap);
    if (baker.directional()) {
        std::filesystem::path direction_out = out;
        direction_out.replace_extension(".direction.exr");
        if (auto d = args.get("--direction-out")) direction_out = *d;
        write_image(direction_out, direction.rgba.empty() ? baker.read_texture(baker.direction()) : direction);
        std::printf("wrote %s (directional specular: the gradient u)\n", direction_out.c_str());
    }
    if (auto preview = args.get("--preview")) write_image(*preview, preview_of(lightmap), exposure);

    nlohmann::json report = bake_stats_json(stats, bake);
    report["atlas"] = atlas_stats_json(atlas);
    report["scene"] = scene.source;
    report["gl"] = context->describe();
    if (!refine_report.is_null()) report["refine"] = refine_report;
    write_report(args, report);
    std::printf("wrote %s (%dx%d, %zu valid texels, %d^3 voxels, %d bounce(s), %zu NaN texels, GPU %.0f ms)\n",
                out.c_str(), stats.lightmap, stats.lightmap, stats.valid_texels, stats.voxel_resolution,
                stats.bounces, stats.nan_texels, report["total_gpu_ms"].get<double>());
    if (stats.nan_texels) log_warn(stats.nan_texels, " non-finite lightmap values");
    return 0;
}

}  // namespace lc
