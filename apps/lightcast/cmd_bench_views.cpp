// lightcast bench views: the paper's experiment 2. SSIM of the indirect light
// sampled from the lightmap against the same cones traced per pixel
// (screen-vct) at several deterministic views; the paper reports > 0.93.
#include "apps/common/cli_args.h"
#include "apps/common/experiments.h"
#include "apps/common/gi_setup.h"
#include "apps/common/scene_setup.h"
#include "apps/lightcast/commands.h"
#include "engine/direct_renderer.h"
#include "engine/gpu_scene.h"
#include "engine/log.h"
#include "gi/gi_sources.h"
#include "gi/update_scheduler.h"
#include "gi/vrlm_marker.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>

namespace lc {

int run_bench_views(int argc, char** argv) {
    ArgParser args("lightcast bench views [options] --out DIR",
                   "Experiment 2 of the paper: at --views deterministic views (the scene's camera or\n"
                   "--look-at, then views from near the bounds' centre at evenly spaced azimuths, a little\n"
                   "below and above it; an eye inside geometry steps back along its view until it is out), the\n"
                   "indirect light sampled from the lightmap (with the specular part\n"
                   "recomputed for that view, as a camera-move frame does) against the same cones traced per\n"
                   "pixel (screen-vct): SSIM of the luminance of the indirect AOV, and of the combined image.\n"
                   "Writes views.csv, views.json and side-by-side PNGs of view 0 (lightmap | per pixel |\n"
                   "4 x |difference|, indirect at +2 EV).");
    add_scene_options(args);
    add_gl_option(args);
    add_camera_options(args);
    add_gi_options(args);
    args.option("--views", "N", "number of views (>= 1; the paper's target holds at >= 5)", "6")
        .option("--size", "WxH", "render size", "480x270")
        .option("--out", "DIR", "output folder", "bench-views");
    if (!args.parse(argc, argv, 2)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    BakeOptions bake = bake_options_from_args(args);
    const int count = parse_int("--views", args.require("--views"), 1, 64);
    const auto [width, height] = parse_size("--size", args.require("--size"));
    const std::filesystem::path out = args.require("--out");
    std::filesystem::create_directories(out);

    Scene scene = load_scene_from_args(args);
    const Camera first = camera_from_args(args, scene);
    atlas_for_lightmap(scene, bake.lightmap);
    auto context = create_context_from_args(args, width, height);
    const float aspect = float(width) / height;
    const std::vector<ExperimentView> views = experiment_views(scene, first, count, aspect);

    GpuScene gpu(scene);
    DirectRenderer renderer(gpu, {1024});
    bake.camera_position = first.position;
    LightmapBaker baker(gpu, renderer.lights(), bake);
    UpdateScheduler scheduler({bake.lightmap, 64});
    const auto t0 = std::chrono::steady_clock::now();
    baker.run_frame(scheduler.plan({true, false, false}), {views[0].pose});
    const double bake_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const LightmapGi lightmap_gi(baker.lightmap());
    const ScreenVctGi screen_gi(baker.grid(), baker.radiance(), baker.cones(), baker.area_lights());

    nlohmann::json rows = nlohmann::json::array();
    std::ofstream csv(out / "views.csv");
    csv << "view,name,eye_x,eye_y,eye_z,forward_x,forward_y,forward_z,ssim_indirect,ssim_combined,mean_indirect_lightmap,"
           "mean_indirect_per_pixel\n";
    double min_ssim = 1.0, sum_ssim = 0.0;
    for (std::size_t v = 0; v < views.size(); ++v) {
        const CameraPose& pose = views[v].pose;
        const Camera cam = camera_of_pose(pose, scene);
        // The specular part for this view, as the server computes it when the client's camera moves.
        if (v > 0) baker.run_frame(scheduler.plan({false, true, false}), {pose, pose, pose});
        FloatImage img[2][2];   // [lightmap, per pixel][indirect, combined]
        for (int g = 0; g < 2; ++g) {
            renderer.set_gi(g == 0 ? static_cast<const GiSource*>(&lightmap_gi) : &screen_gi);
            for (int o = 0; o < 2; ++o) {
                renderer.set_output(o == 0 ? RenderOutput::Indirect : RenderOutput::Combined);
                img[g][o] = renderer.render(cam, width, height);
            }
        }
        renderer.set_gi(nullptr);
        const double s_ind = ssim_luminance(img[0][0], img[1][0]);
        const double s_comb = ssim_luminance(img[0][1], img[1][1]);
        auto mean_lum = [](const FloatImage& im) {
            double s = 0;
            for (std::size_t i = 0; i < im.rgba.size(); i += 4)
                s += 0.2126 * im.rgba[i] + 0.7152 * im.rgba[i + 1] + 0.0722 * im.rgba[i + 2];
            return s / std::max<std::size_t>(im.rgba.size() / 4, 1);
        };
        const double m0 = mean_lum(img[0][0]), m1 = mean_lum(img[1][0]);
        min_ssim = std::min(min_ssim, s_ind);
        sum_ssim += s_ind;
        const glm::vec3 f = pose.forward();
        csv << v << ",\"" << views[v].name << "\"," << pose.position.x << "," << pose.position.y << "," << pose.position.z
            << "," << f.x << "," << f.y << "," << f.z << "," << s_ind << "," << s_comb << "," << m0 << "," << m1 << "\n";
        rows.push_back({{"view", v}, {"name", views[v].name},
                        {"eye", {pose.position.x, pose.position.y, pose.position.z}},
                        {"forward", {f.x, f.y, f.z}}, {"yfov_deg", glm::degrees(pose.yfov)},
                        {"ssim_indirect", s_ind}, {"ssim_combined", s_comb},
                        {"mean_indirect_luminance", {{"lightmap", m0}, {"per_pixel", m1}}}});
        std::printf("view %zu (%s): SSIM indirect %.4f, combined %.4f\n", v, views[v].name.c_str(), s_ind, s_comb);
        std::fflush(stdout);
        if (v == 0) {
            write_image(out / "view0_indirect_side_by_side.png",
                        side_by_side({img[0][0], img[1][0], abs_difference(img[0][0], img[1][0], 4.0f)}), 2.0f);
            write_image(out / "view0_combined_side_by_side.png", side_by_side({img[0][1], img[1][1]}), 0.0f);
        }
    }
    nlohmann::json j;
    j["scene"] = scene.source;
    j["gl"] = context->describe();
    j["lightmap"] = bake.lightmap;
    j["voxels"] = bake.voxels;
    j["cones"] = bake.cones.diffuse_cones;
    j["bounces"] = bake.bounces;
    j["size"] = {width, height};
    j["bake_seconds"] = bake_s;
    j["views"] = rows;
    j["ssim_indirect_min"] = min_ssim;
    j["ssim_indirect_mean"] = sum_ssim / views.size();
    j["paper_target"] = 0.93;
    j["meets_target"] = min_ssim > 0.93;
    j["metric"] = "SSIM of luminance (8x8 windows, stride 4, range of the per-pixel image), indirect AOV: lightmap GI "
                  "(specular A retraced for each view) vs screen-vct per-pixel cones of the same volume";
    std::ofstream(out / "views.json") << j.dump(2) << '\n';
    std::printf("SSIM indirect: min %.4f, mean %.4f over %zu views (paper: > 0.93); wrote %s/views.json\n", min_ssim,
                sum_ssim / views.size(), views.size(), out.c_str());
    return 0;
}

}  // namespace lc
