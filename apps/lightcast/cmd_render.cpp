// lightcast render: the native reference client's frame, written to a file.
#include "apps/common/cli_args.h"
#include "apps/common/gi_setup.h"
#include "apps/common/progress.h"
#include "apps/common/scene_setup.h"
#include "apps/lightcast/commands.h"
#include "engine/direct_renderer.h"
#include "engine/gpu_scene.h"
#include "engine/log.h"
#include "gi/gi_sources.h"

#include <chrono>
#include <optional>
#include <cstdio>
#include <memory>

namespace lc {
namespace {

RenderOutput parse_aov(const std::string& v) {
    if (v == "combined") return RenderOutput::Combined;
    if (v == "direct") return RenderOutput::Direct;
    if (v == "indirect") return RenderOutput::Indirect;
    if (v == "albedo") return RenderOutput::Albedo;
    if (v == "irradiance") return RenderOutput::LightmapIrradiance;
    throw UsageError("--aov " + v + ": expected combined, direct, indirect, albedo or irradiance");
}

}  // namespace

int run_render(int argc, char** argv) {
    ArgParser args("lightcast render [options] --out IMG.png|IMG.exr",
                   "Renders the scene as the native reference client: direct light (punctual lights with\n"
                   "shadow maps, Lambert + GGX BRDF), emission, and indirect light (--gi). PNG is\n"
                   "display-encoded (exposure, clamp, sRGB); EXR keeps linear float radiance.");
    add_scene_options(args);
    add_gl_option(args);
    add_camera_options(args);
    args.option("--size", "WxH", "image size in pixels", "1280x720")
        .option("--gi", "none|lightmap|screen-vct",
                "indirect light: none; the lightmap through TEXCOORD_1 (from --lightmap-in, else baked\n"
                "now); or the same cones traced per pixel (the view-dependent reference)", "none")
        .option("--lightmap-in", "LM.exr", "a lightmap from 'lightcast bake' (same scene; its size is the --lightmap\n"
                "unless that is given)")
        .option("--direction-in", "U.exr", "with --lightmap-in: its directional-specular gradient (bake --specular\n"
                "directional writes LM.direction.exr); the specular part is then evaluated for this camera")
        .option("--aov", "combined|direct|indirect|albedo|irradiance",
                "what to write (irradiance: the GI's diffuse RGB as it is, irradiance / pi, no albedo; e.g. a bench error --map)",
                "combined")
        .option("--exposure", "EV", "exposure in stops applied before PNG encoding", "0")
        .option("--shadow-res", "N", "shadow map resolution in texels", "1024")
        .option("--out", "IMG", "output image (.png or .exr)");
    add_gi_options(args);
    if (!args.parse(argc, argv)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    const std::string out = args.require("--out");
    const auto [width, height] = parse_size("--size", args.require("--size"));
    const float exposure = parse_float("--exposure", args.require("--exposure"));
    const std::string gi_mode = args.require("--gi");
    if (gi_mode != "none" && gi_mode != "lightmap" && gi_mode != "screen-vct")
        throw UsageError("--gi " + gi_mode + ": expected none, lightmap or screen-vct");
    const RenderOutput aov = parse_aov(args.require("--aov"));
    DirectRendererOptions options;
    options.shadow_resolution = parse_int("--shadow-res", args.require("--shadow-res"), 16, 8192);
    BakeOptions bake = bake_options_from_args(args);
    // A lightmap from a file sets the atlas size unless --lightmap says otherwise.
    std::optional<FloatImage> lightmap_in;
    if (auto in = args.get("--lightmap-in"); in && gi_mode == "lightmap") {
        lightmap_in = read_exr(*in);
        if (!args.has("--lightmap")) bake.lightmap = lightmap_in->width;
    }

    Scene scene = load_scene_from_args(args);
    const Camera camera = camera_from_args(args, scene);
    // Both GI modes need the atlas: screen-vct traces the volume that the
    // lightmap bake lights (bounces included), so the two stay comparable.
    if (gi_mode != "none") atlas_for_lightmap(scene, bake.lightmap);

    auto context = create_context_from_args(args, width, height);

    const auto start = std::chrono::steady_clock::now();
    GpuScene gpu_scene(scene);
    DirectRenderer renderer(gpu_scene, options);
    renderer.set_output(aov);
    std::unique_ptr<LightmapBaker> baker;
    std::unique_ptr<GiSource> gi;
    auto bake_now = [&] {
        bake.camera_position = camera.position;
        baker = std::make_unique<LightmapBaker>(gpu_scene, renderer.lights(), bake);
        ProgressReporter progress("bake");
        baker->bake([&](const std::string& stage, float done) { progress(stage, done); });
    };
    if (gi_mode == "lightmap") {
        if (auto in = args.get("--lightmap-in")) {
            const FloatImage& lm = *lightmap_in;
            if (lm.width != bake.lightmap || lm.height != bake.lightmap)
                throw UsageError(cat(*in, " is ", lm.width, "x", lm.height, " but --lightmap is ", bake.lightmap,
                                     " (pass the --lightmap it was baked with)"));
            FloatImage direction;
            if (auto d = args.get("--direction-in")) {
                direction = read_exr(*d);
                if (direction.width != lm.width || direction.height != lm.height)
                    throw UsageError(cat(*d, " is ", direction.width, "x", direction.height, " but ", *in, " is ", lm.width,
                                         "x", lm.height));
            }
            gi = std::make_unique<LightmapGi>(lm, direction);
        } else {
            bake_now();
            gi = std::make_unique<LightmapGi>(baker->lightmap(), baker->directional() ? baker->direction() : 0);
        }
    } else if (gi_mode == "screen-vct") {
        bake_now();
        gi = std::make_unique<ScreenVctGi>(baker->grid(), baker->radiance(), baker->cones(), baker->area_lights());
    }
    renderer.set_gi(gi.get());
    const FloatImage image = renderer.render(camera, width, height);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    write_image(out, image, exposure);
    std::printf("wrote %s (%dx%d, camera '%s', gi %s, %.0f ms)\n", out.c_str(), width, height, camera.name.c_str(),
                gi_mode.c_str(), ms);
    return 0;
}

}  // namespace lc
