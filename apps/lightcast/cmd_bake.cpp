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

}  // namespace

int run_bake(int argc, char** argv) {
    ArgParser args("lightcast bake [options] --out LM.exr",
                   "Computes the whole lightmap with texture-space voxel cone tracing: TSG, voxelization,\n"
                   "light injection, mips, diffuse cones (RGB = irradiance / pi) and one specular cone\n"
                   "for the chosen camera (A = luminance), extra bounces, dilation. Writes RGBA float EXR\n"
                   "in TEXCOORD_1 layout (first row = v 0).");
    add_scene_options(args);
    add_gl_option(args);
    add_camera_options(args);
    add_gi_options(args);
    args.option("--out", "LM.exr", "the lightmap (RGBA float EXR)")
        .option("--preview", "LM.png", "RGB and A side by side, display-encoded")
        .option("--exposure", "EV", "exposure of the preview in stops", "0")
        .option("--stats", "stats.json", "sizes, NaN count and per-stage CPU/GPU milliseconds")
        .option("--atlas-out", "OUT.gltf", "also write the atlased scene the lightmap belongs to");
    if (!args.parse(argc, argv)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    const std::string out = args.require("--out");
    BakeOptions bake = bake_options_from_args(args);
    const float exposure = parse_float("--exposure", args.require("--exposure"));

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
    if (auto path = args.get("--stats")) {
        std::ofstream f(*path);
        f << report.dump(2) << '\n';
        if (!f) throw std::runtime_error(*path + ": cannot write");
    }
    std::printf("wrote %s (%dx%d, %zu valid texels, %d^3 voxels, %d bounce(s), %zu NaN texels, GPU %.0f ms)\n",
                out.c_str(), stats.lightmap, stats.lightmap, stats.valid_texels, stats.voxel_resolution,
                stats.bounces, stats.nan_texels, report["total_gpu_ms"].get<double>());
    if (stats.nan_texels) log_warn(stats.nan_texels, " non-finite lightmap values");
    return 0;
}

}  // namespace lc
