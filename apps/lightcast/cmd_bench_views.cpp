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
#include <cmath>
#include <memory>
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
                   "The specular part alone (--specular view or directional): the combined image with the\n"
                   "lightmap's diffuse and its specular part against the same diffuse with the specular cone\n"
                   "traced per pixel (SSIM, and the relative RMSE of the specular AOV); directional also reports\n"
                   "the candidate without the gradient (the luminance of RGB alone, u = 0).\n"
                   "Writes views.csv, views.json and side-by-side PNGs of view 0 (lightmap | per pixel |\n"
                   "4 x |difference|, indirect and specular at +2 EV).");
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
    UpdateScheduler scheduler({bake.lightmap, 64, 0, bake.specular == SpecularMode::View});
    const auto t0 = std::chrono::steady_clock::now();
    baker.run_frame(scheduler.plan({true, false, false}), {views[0].pose});
    const double bake_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const bool directional = baker.directional();
    const LightmapGi lightmap_gi(baker.lightmap(), directional ? baker.direction() : 0);
    const ScreenVctGi screen_gi(baker.grid(), baker.radiance(), baker.cones(), baker.area_lights());
    // The specular part alone: the same diffuse with the specular cone per pixel.
    const LightmapPixelSpecularGi pixel_specular_gi(baker.lightmap(), baker.grid(), baker.radiance(), baker.cones());
    // Directional mode's no-gradient candidate: the luminance of RGB alone (u = 0).
    FloatImage no_gradient;
    no_gradient.width = no_gradient.height = bake.lightmap;
    no_gradient.rgba.assign(std::size_t(bake.lightmap) * bake.lightmap * 4, 0.0f);
    std::unique_ptr<LightmapGi> ambient_gi;
    if (directional) ambient_gi = std::make_unique<LightmapGi>(baker.read_lightmap(), no_gradient);

    auto mean_lum = [](const FloatImage& im) {
        double s = 0;
        for (std::size_t i = 0; i < im.rgba.size(); i += 4)
            s += 0.2126 * im.rgba[i] + 0.7152 * im.rgba[i + 1] + 0.0722 * im.rgba[i + 2];
        return s / std::max<std::size_t>(im.rgba.size() / 4, 1);
    };
    // RMS of the luminance difference over the reference's mean luminance.
    auto rel_rmse = [&](const FloatImage& test, const FloatImage& ref) {
        double s = 0;
        for (std::size_t i = 0; i < ref.rgba.size(); i += 4) {
            const double d = 0.2126 * (test.rgba[i] - ref.rgba[i]) + 0.7152 * (test.rgba[i + 1] - ref.rgba[i + 1]) +
                             0.0722 * (test.rgba[i + 2] - ref.rgba[i + 2]);
            s += d * d;
        }
        return std::sqrt(s / std::max<std::size_t>(ref.rgba.size() / 4, 1)) / std::max(mean_lum(ref), 1e-12);
    };

    nlohmann::json rows = nlohmann::json::array();
    std::ofstream csv(out / "views.csv");
    csv << "view,name,eye_x,eye_y,eye_z,forward_x,forward_y,forward_z,ssim_indirect,ssim_combined,mean_indirect_lightmap,"
           "mean_indirect_per_pixel,ssim_combined_specular,specular_rel_rmse,specular_mean_ratio,diffuse_rel_rmse,"
           "ssim_combined_specular_no_gradient,specular_rel_rmse_no_gradient\n";
    double min_ssim = 1.0, sum_ssim = 0.0, min_spec_ssim = 1.0, max_spec_rmse = 0.0;
    for (std::size_t v = 0; v < views.size(); ++v) {
        const CameraPose& pose = views[v].pose;
        const Camera cam = camera_of_pose(pose, scene);
        // The specular part for this view, as the server computes it when the
        // client's camera moves (View mode; a directional lightmap needs nothing).
        if (v > 0) baker.run_frame(scheduler.plan({false, true, false}), {pose, pose, pose});
        const auto draw = [&](const GiSource& gi, RenderOutput output) {
            renderer.set_gi(&gi);
            renderer.set_output(output);
            return renderer.render(cam, width, height);
        };
        const FloatImage lm_ind = draw(lightmap_gi, RenderOutput::Indirect), lm_comb = draw(lightmap_gi, RenderOutput::Combined);
        const FloatImage px_ind = draw(screen_gi, RenderOutput::Indirect), px_comb = draw(screen_gi, RenderOutput::Combined);
        const FloatImage ps_comb = draw(pixel_specular_gi, RenderOutput::Combined);
        const FloatImage ps_spec = draw(pixel_specular_gi, RenderOutput::IndirectSpecular);
        const FloatImage lm_spec = draw(lightmap_gi, RenderOutput::IndirectSpecular);
        const FloatImage lm_diff = draw(lightmap_gi, RenderOutput::IndirectDiffuse);
        const FloatImage px_diff = draw(screen_gi, RenderOutput::IndirectDiffuse);
        renderer.set_gi(nullptr);
        const double s_ind = ssim_luminance(lm_ind, px_ind);
        const double s_comb = ssim_luminance(lm_comb, px_comb);
        // The specular part alone: same diffuse, client-evaluated vs per-pixel specular cone.
        const double s_spec = ssim_luminance(lm_comb, ps_comb);
        const double spec_rmse = rel_rmse(lm_spec, ps_spec);
        const double spec_ratio = mean_lum(lm_spec) / std::max(mean_lum(ps_spec), 1e-12);
        const double diff_rmse = rel_rmse(lm_diff, px_diff);
        double s_spec_ng = -1.0, spec_rmse_ng = -1.0;
        if (ambient_gi) {
            s_spec_ng = ssim_luminance(draw(*ambient_gi, RenderOutput::Combined), ps_comb);
            spec_rmse_ng = rel_rmse(draw(*ambient_gi, RenderOutput::IndirectSpecular), ps_spec);
            renderer.set_gi(nullptr);
        }
        const double m0 = mean_lum(lm_ind), m1 = mean_lum(px_ind);
        min_ssim = std::min(min_ssim, s_ind);
        sum_ssim += s_ind;
        min_spec_ssim = std::min(min_spec_ssim, s_spec);
        max_spec_rmse = std::max(max_spec_rmse, spec_rmse);
        const glm::vec3 f = pose.forward();
        csv << v << ",\"" << views[v].name << "\"," << pose.position.x << "," << pose.position.y << "," << pose.position.z
            << "," << f.x << "," << f.y << "," << f.z << "," << s_ind << "," << s_comb << "," << m0 << "," << m1 << ","
            << s_spec << "," << spec_rmse << "," << spec_ratio << "," << diff_rmse << "," << s_spec_ng << ","
            << spec_rmse_ng << "\n";
        nlohmann::json row = {{"view", v}, {"name", views[v].name},
                              {"eye", {pose.position.x, pose.position.y, pose.position.z}},
                              {"forward", {f.x, f.y, f.z}}, {"yfov_deg", glm::degrees(pose.yfov)},
                              {"ssim_indirect", s_ind}, {"ssim_combined", s_comb},
                              {"mean_indirect_luminance", {{"lightmap", m0}, {"per_pixel", m1}}},
                              {"specular", {{"ssim_combined", s_spec}, {"rel_rmse", spec_rmse}, {"mean_ratio", spec_ratio},
                                            {"mean_luminance_per_pixel", mean_lum(ps_spec)}}},
                              {"diffuse_rel_rmse", diff_rmse}};
        if (ambient_gi) row["specular_no_gradient"] = {{"ssim_combined", s_spec_ng}, {"rel_rmse", spec_rmse_ng}};
        rows.push_back(row);
        std::printf("view %zu (%s): SSIM indirect %.4f, combined %.4f; specular alone: SSIM combined %.4f, rel. RMSE %.3f, "
                    "mean ratio %.3f%s\n",
                    v, views[v].name.c_str(), s_ind, s_comb, s_spec, spec_rmse, spec_ratio,
                    ambient_gi ? cat(" (no gradient: SSIM ", s_spec_ng, ", RMSE ", spec_rmse_ng, ")").c_str() : "");
        std::fflush(stdout);
        if (v == 0) {
            write_image(out / "view0_indirect_side_by_side.png",
                        side_by_side({lm_ind, px_ind, abs_difference(lm_ind, px_ind, 4.0f)}), 2.0f);
            write_image(out / "view0_combined_side_by_side.png", side_by_side({lm_comb, px_comb}), 0.0f);
            write_image(out / "view0_specular_side_by_side.png",
                        side_by_side({lm_spec, ps_spec, abs_difference(lm_spec, ps_spec, 4.0f)}), 2.0f);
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
    j["specular_mode"] = to_string(bake.specular);
    j["specular_ssim_combined_min"] = min_spec_ssim;
    j["specular_rel_rmse_max"] = max_spec_rmse;
    j["specular_target"] = 0.95;
    j["metric"] = "SSIM of luminance (8x8 windows, stride 4, range of the per-pixel image), indirect AOV: lightmap GI "
                  "(view: specular A retraced for each view; directional: evaluated per pixel from A and u) vs "
                  "screen-vct per-pixel cones of the same volume. specular.*: the combined image with the lightmap's "
                  "diffuse and its specular part vs the same diffuse with the specular cone traced per pixel; rel_rmse "
                  "of the specular AOV's luminance over its per-pixel mean";
    std::ofstream(out / "views.json") << j.dump(2) << '\n';
    std::printf("SSIM indirect: min %.4f, mean %.4f over %zu views (paper: > 0.93); specular (%s) alone: combined SSIM "
                "min %.4f (target 0.95), rel. RMSE max %.3f; wrote %s/views.json\n",
                min_ssim, sum_ssim / views.size(), views.size(), to_string(bake.specular), min_spec_ssim, max_spec_rmse,
                out.c_str());
    return 0;
}

}  // namespace lc
