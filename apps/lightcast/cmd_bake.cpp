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
#include "gi/reference_tracer.h"

#include <cstdio>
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

// --reference: the CPU path-traced ground truth, atlased exactly as the
// normal bake atlases (same scene loading, lights and atlas call), so both
// EXRs are texel-aligned. Needs no GL context.
int run_reference_bake(const ArgParser& args, const std::string& out, int lightmap, float exposure) {
    ReferenceOptions ref;
    ref.lightmap = lightmap;
    ref.spp = parse_int("--spp", args.require("--spp"), 1, 1 << 20);
    ref.max_bounces = parse_int("--max-bounces", args.require("--max-bounces"), 1, 1000);
    ref.threads = parse_int("--threads", args.require("--threads"), 0, 1024);
    const std::string seed = args.require("--seed");
    try {
        std::size_t used = 0;
        ref.seed = std::stoull(seed, &used);
        if (used != seed.size() || seed.find('-') != std::string::npos) throw std::invalid_argument(seed);
    } catch (const std::exception&) {
        throw UsageError("--seed " + seed + ": expected a non-negative integer");
    }

    Scene scene = load_scene_from_args(args);
    const AtlasStats atlas = atlas_for_lightmap(scene, lightmap);
    if (auto path = args.get("--atlas-out")) write_gltf(scene, *path);
    ProgressReporter progress("reference");
    ref.progress = [&](const std::string& stage, float done) { progress(stage, done); };
    const ReferenceResult result = trace_reference(scene, ref);
    write_image(out, result.lightmap);
    if (auto preview = args.get("--preview")) {
        FloatImage shown = result.lightmap;   // A = -1 off the surface: show it as 0
        for (std::size_t i = 3; i < shown.rgba.size(); i += 4) shown.rgba[i] = std::max(shown.rgba[i], 0.0f);
        write_image(*preview, preview_of(shown), exposure);
    }

    const ReferenceStats& s = result.stats;
    nlohmann::json report = {{"mode", "reference"},
                             {"lightmap", s.lightmap},
                             {"spp", s.spp},
                             {"max_bounces", s.max_bounces},
                             {"roulette_from_bounce", ref.roulette_from},
                             {"seed", s.seed},
                             {"threads", s.threads},
                             {"surface_texels", s.surface_texels},
                             {"buried_texels", s.buried_texels},
                             {"valid_texels", s.valid_texels},
                             {"paths", s.paths},
                             {"rays", s.rays},
                             {"non_finite_samples", s.non_finite_samples},
                             {"seconds", s.seconds},
                             {"mean_luminance", s.mean_luminance},
                             {"mean_std_error", s.mean_std_error},
                             {"mean_relative_std_error", s.mean_relative_std_error},
                             {"alpha", "standard error of the RGB luminance; -1 where no value (no surface or buried)"}};
    report["atlas"] = atlas_stats_json(atlas);
    report["scene"] = scene.source;
    write_report(args, report);
    std::printf("wrote %s (%dx%d reference, %zu valid texels, %d spp, up to %d bounces, %.1f s, "
                "mean relative standard error %.4f)\n",
                out.c_str(), s.lightmap, s.lightmap, s.valid_texels, s.spp, s.max_bounces, s.seconds,
                s.mean_relative_std_error);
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
                   "of other surfaces, no direct punctual light), many bounces with Russian roulette after 3;\n"
                   "A = the standard error of each texel's luminance, -1 where a texel has no value. The\n"
                   "scene is atlased as for the normal bake, so the two EXRs are texel-aligned; --voxels,\n"
                   "--cones, --bounces and the camera flags do not apply. See docs/reference.md.");
    add_scene_options(args);
    add_gl_option(args);
    add_camera_options(args);
    add_gi_options(args);
    args.option("--out", "LM.exr", "the lightmap (RGBA float EXR)")
        .option("--preview", "LM.png", "RGB and A side by side, display-encoded")
        .option("--exposure", "EV", "exposure of the preview in stops", "0")
        .option("--stats", "stats.json", "sizes, NaN count and per-stage CPU/GPU milliseconds")
        .option("--atlas-out", "OUT.gltf", "also write the atlased scene the lightmap belongs to")
        .flag("--reference", "path-traced ground truth on the CPU instead of cone tracing")
        .option("--spp", "N", "--reference: paths per texel (noise falls as 1/sqrt(N))", "64")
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
    const FloatImage lightmap = baker.read_lightmap();
    write_image(out, lightmap);
    if (auto preview = args.get("--preview")) write_image(*preview, preview_of(lightmap), exposure);

    nlohmann::json report = bake_stats_json(stats, bake);
    report["atlas"] = atlas_stats_json(atlas);
    report["scene"] = scene.source;
    report["gl"] = context->describe();
    write_report(args, report);
    std::printf("wrote %s (%dx%d, %zu valid texels, %d^3 voxels, %d bounce(s), %zu NaN texels, GPU %.0f ms)\n",
                out.c_str(), stats.lightmap, stats.lightmap, stats.valid_texels, stats.voxel_resolution,
                stats.bounces, stats.nan_texels, report["total_gpu_ms"].get<double>());
    if (stats.nan_texels) log_warn(stats.nan_texels, " non-finite lightmap values");
    return 0;
}

}  // namespace lc
