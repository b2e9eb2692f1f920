// lightcast bench views: the paper's experiment 2. SSIM of the indirect light
// sampled from the lightmap against the same cones traced per pixel
// (screen-vct) at several deterministic views; the paper reports > 0.93.
#include "apps/common/cli_args.h"
#include "apps/common/experiments.h"
#include "apps/common/gi_setup.h"
#include "apps/common/progress.h"
#include "apps/common/scene_setup.h"
#include "apps/lightcast/commands.h"
#include "engine/direct_renderer.h"
#include "engine/gpu_scene.h"
#include "engine/log.h"
#include "gi/gi_sources.h"
#include "gi/reference_tracer.h"
#include "gi/update_scheduler.h"
#include "gi/vrlm_marker.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>

namespace lc {
namespace {

double luminance_at(const FloatImage& im, std::size_t pixel) {
    const float* c = &im.rgba[pixel * 4];
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

double mean_luminance(const FloatImage& im) {
    double s = 0;
    const std::size_t pixels = im.rgba.size() / 4;
    for (std::size_t i = 0; i < pixels; ++i) s += luminance_at(im, i);
    return s / std::max<std::size_t>(pixels, 1);
}

// The specular part's ground truth for one view: per pixel, the Fresnel
// factor times the specular cone cap's mean luminance, path-traced
// (trace_specular_caps) from the surface the renderer rasterises there.
struct SpecularTruth {
    FloatImage specular;               // as RenderOutput::IndirectSpecular
    std::vector<double> variance;      // of each pixel's luminance (squared standard error)
    double seconds = 0.0;
};

SpecularTruth path_traced_specular(const Scene& scene, DirectRenderer& renderer, const Camera& cam, int width,
                                   int height, const ReferenceOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    renderer.set_gi(nullptr);
    renderer.set_output(RenderOutput::SurfacePoint);
    const FloatImage points = renderer.render(cam, width, height);
    renderer.set_output(RenderOutput::SurfaceNormal);
    const FloatImage normals = renderer.render(cam, width, height);
    renderer.set_output(RenderOutput::SpecularFresnel);
    SpecularTruth truth{renderer.render(cam, width, height), {}, 0.0};
    const std::size_t pixels = std::size_t(width) * height;
    std::vector<SpecularCap> caps(pixels);
    for (std::size_t i = 0; i < pixels; ++i) {
        const glm::vec3 n(normals.rgba[i * 4], normals.rgba[i * 4 + 1], normals.rgba[i * 4 + 2]);
        if (!(glm::dot(n, n) > 0.5f)) continue;   // no surface here
        const glm::vec3 p(points.rgba[i * 4], points.rgba[i * 4 + 1], points.rgba[i * 4 + 2]);
        const float roughness = points.rgba[i * 4 + 3];
        const glm::vec3 v = glm::normalize(cam.position - p);
        caps[i] = {p, n, glm::normalize(glm::reflect(-v, n)), specular_cap_tan(roughness)};
    }
    const std::vector<CapEstimate> caps_light = trace_specular_caps(scene, caps, options);
    truth.variance.assign(pixels, 0.0);
    for (std::size_t i = 0; i < pixels; ++i) {
        const double fresnel_luminance = luminance_at(truth.specular, i);
        for (int c = 0; c < 3; ++c) truth.specular.rgba[i * 4 + c] *= caps_light[i].luminance;
        const double se = fresnel_luminance * caps_light[i].std_error;
        truth.variance[i] = se * se;
    }
    truth.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return truth;
}

// RMS of the luminance difference against the truth, its noise taken out,
// over the truth's mean luminance.
double rel_rmse_against_truth(const FloatImage& test, const SpecularTruth& truth) {
    double s = 0, noise = 0;
    const std::size_t pixels = truth.variance.size();
    for (std::size_t i = 0; i < pixels; ++i) {
        const double d = luminance_at(test, i) - luminance_at(truth.specular, i);
        s += d * d;
        noise += truth.variance[i];
    }
    return std::sqrt(std::max(s - noise, 0.0) / std::max<std::size_t>(pixels, 1)) /
           std::max(mean_luminance(truth.specular), 1e-12);
}

// Each candidate's score against the truth: the lightmap's specular part,
// the per-pixel specular cone's and (directional) the u = 0 candidate's.
struct TruthScores {
    double mean = -1.0, rel_se = -1.0;   // the truth's mean luminance, its RMS SE over that (-1: not traced)
    double rmse_lightmap = -1.0, rmse_per_pixel = -1.0, rmse_no_gradient = -1.0;   // noise taken out
    double ssim_lightmap = -1.0, ssim_per_pixel = -1.0, ssim_no_gradient = -1.0;   // combined images
    double ratio_lightmap = -1.0, ratio_per_pixel = -1.0;                          // of the mean luminance
    std::vector<double> csv() const {
        return {mean, rel_se, rmse_lightmap, rmse_per_pixel, rmse_no_gradient, ssim_lightmap, ssim_per_pixel,
                ssim_no_gradient, ratio_lightmap, ratio_per_pixel};
    }
};

// `combined` with its specular part `specular` swapped for another one.
FloatImage with_specular(const FloatImage& combined, const FloatImage& specular, const FloatImage& other) {
    FloatImage out = combined;
    for (std::size_t i = 0; i < out.rgba.size(); ++i)
        if (i % 4 != 3) out.rgba[i] += other.rgba[i] - specular.rgba[i];
    return out;
}

}  // namespace

int run_bench_views(int argc, char** argv) {
    ArgParser args("lightcast bench views [options] --out DIR",
                   "Experiment 2 of the paper: at --views deterministic views (the scene's camera or\n"
                   "--look-at, then views from near the bounds' centre at evenly spaced azimuths, a little\n"
                   "below and above it; an eye inside geometry steps forward along its view until it is out,\n"
                   "so it looks away from the solid), the indirect light sampled from the lightmap (with the specular part\n"
                   "recomputed for that view, as a camera-move frame does) against the same cones traced per\n"
                   "pixel (screen-vct): SSIM of the luminance of the indirect AOV, and of the combined image.\n"
                   "The specular part alone (--specular view or directional): the combined image with the\n"
                   "lightmap's diffuse and its specular part against the same diffuse with the specular cone\n"
                   "traced per pixel (SSIM, and the relative RMSE of the specular AOV); directional also reports\n"
                   "the candidate without the gradient (the luminance of RGB alone, u = 0).\n"
                   "--specular-paths N: the specular part's ground truth per pixel as well (N paths over each\n"
                   "pixel's specular cone cap, Embree on the CPU) and every candidate's error against it.\n"
                   "Writes views.csv, views.json and side-by-side PNGs of view 0 (lightmap | per pixel |\n"
                   "4 x |difference|, indirect and specular at +2 EV); with --specular-paths, of every view's\n"
                   "specular AOV (lightmap | per-pixel cones | truth | 4 x |each - truth|).");
    add_scene_options(args);
    add_gl_option(args);
    add_camera_options(args);
    add_gi_options(args);
    args.option("--views", "N", "number of views (>= 1; the paper's target holds at >= 5)", "6")
        .option("--size", "WxH", "render size", "480x270")
        .option("--specular-paths", "N", "> 0: paths per pixel for the path-traced specular truth (noise taken\n"
                "out of its RMSE; 256 gives a relative SE of a few % on the glossy box); 0 = off", "0")
        .option("--lightmap-in", "LM.exr", "--specular directional: score this lightmap ('lightcast bake', e.g. a\n"
                "refined one) instead of the bench's own bake (its volume still traces the per-pixel cones; its\n"
                "size is the --lightmap unless that is given)")
        .option("--direction-in", "U.exr", "with --lightmap-in: its gradient (bake's LM.direction.exr)")
        .option("--out", "DIR", "output folder", "bench-views");
    if (!args.parse(argc, argv, 2)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    BakeOptions bake = bake_options_from_args(args);
    const int count = parse_int("--views", args.require("--views"), 1, 64);
    const auto [width, height] = parse_size("--size", args.require("--size"));
    const std::filesystem::path out = args.require("--out");
    const int specular_paths = parse_int("--specular-paths", args.require("--specular-paths"), 0, 1 << 20);
    std::optional<FloatImage> lightmap_in, direction_in;
    if (auto in = args.get("--lightmap-in")) {
        if (bake.specular != SpecularMode::Directional)
            throw UsageError("--lightmap-in needs --specular directional (a file's view-mode A holds one eye's specular)");
        const auto d = args.get("--direction-in");
        if (!d) throw UsageError("--lightmap-in needs --direction-in (the gradient the file was baked with)");
        lightmap_in = read_exr(*in);
        direction_in = read_exr(*d);
        if (!args.has("--lightmap")) bake.lightmap = lightmap_in->width;   // as render --lightmap-in
        if (lightmap_in->width != bake.lightmap || lightmap_in->height != bake.lightmap)
            throw UsageError(cat(*in, " is ", lightmap_in->width, "x", lightmap_in->height, " but --lightmap is ",
                                 bake.lightmap, " (pass the --lightmap it was baked with)"));
        if (direction_in->width != lightmap_in->width || direction_in->height != lightmap_in->height)
            throw UsageError(cat(*d, " is ", direction_in->width, "x", direction_in->height, " but ", *in, " is ",
                                 lightmap_in->width, "x", lightmap_in->height));
    } else if (args.has("--direction-in")) {
        throw UsageError("--direction-in needs --lightmap-in");
    }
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
    const LightmapGi lightmap_gi = lightmap_in ? LightmapGi(*lightmap_in, *direction_in)
                                               : LightmapGi(baker.lightmap(), directional ? baker.direction() : 0);
    const ScreenVctGi screen_gi(baker.grid(), baker.radiance(), baker.cones(), baker.area_lights());
    // The specular part alone: the same diffuse with the specular cone per pixel.
    const LightmapPixelSpecularGi pixel_specular_gi(baker.lightmap(), baker.grid(), baker.radiance(), baker.cones());
    // Directional mode's no-gradient candidate: the luminance of RGB alone (u = 0).
    FloatImage no_gradient;
    no_gradient.width = no_gradient.height = bake.lightmap;
    no_gradient.rgba.assign(std::size_t(bake.lightmap) * bake.lightmap * 4, 0.0f);
    std::unique_ptr<LightmapGi> ambient_gi;
    if (directional)
        ambient_gi = std::make_unique<LightmapGi>(lightmap_in ? *lightmap_in : baker.read_lightmap(), no_gradient);
    ReferenceOptions truth_options;
    truth_options.spp = std::max(specular_paths, 1);
    ProgressReporter truth_progress("specular truth");
    truth_options.progress = [&](const std::string& stage, float done) { truth_progress(stage, done); };
    // RMS of the luminance difference over the reference's mean luminance.
    auto rel_rmse = [&](const FloatImage& test, const FloatImage& ref) {
        double s = 0;
        for (std::size_t i = 0; i < ref.rgba.size(); i += 4) {
            const double d = 0.2126 * (test.rgba[i] - ref.rgba[i]) + 0.7152 * (test.rgba[i + 1] - ref.rgba[i + 1]) +
                             0.0722 * (test.rgba[i + 2] - ref.rgba[i + 2]);
            s += d * d;
        }
        return std::sqrt(s / std::max<std::size_t>(ref.rgba.size() / 4, 1)) / std::max(mean_luminance(ref), 1e-12);
    };

    nlohmann::json rows = nlohmann::json::array();
    std::ofstream csv(out / "views.csv");
    csv << "view,name,eye_x,eye_y,eye_z,forward_x,forward_y,forward_z,ssim_indirect,ssim_combined,mean_indirect_lightmap,"
           "mean_indirect_per_pixel,ssim_combined_specular,specular_rel_rmse,specular_mean_ratio,diffuse_rel_rmse,"
           "ssim_combined_specular_no_gradient,specular_rel_rmse_no_gradient,truth_mean_specular,truth_rel_se,"
           "truth_rel_rmse_lightmap,truth_rel_rmse_per_pixel,truth_rel_rmse_no_gradient,truth_ssim_lightmap,"
           "truth_ssim_per_pixel,truth_ssim_no_gradient,truth_mean_ratio_lightmap,truth_mean_ratio_per_pixel\n";
    double min_ssim = 1.0, sum_ssim = 0.0, min_spec_ssim = 1.0, max_spec_rmse = 0.0;
    double truth_ssim_min_lightmap = 1.0, truth_ssim_min_per_pixel = 1.0;   // against the path-traced specular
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
        // A lightmap from a file has its own diffuse part: swap the specular part
        // alone into the bench's own image.
        const FloatImage lm_spec_comb = lightmap_in ? with_specular(ps_comb, ps_spec, lm_spec) : lm_comb;
        const double s_spec = ssim_luminance(lm_spec_comb, ps_comb);
        const double spec_rmse = rel_rmse(lm_spec, ps_spec);
        const double spec_ratio = mean_luminance(lm_spec) / std::max(mean_luminance(ps_spec), 1e-12);
        const double diff_rmse = rel_rmse(lm_diff, px_diff);
        double s_spec_ng = -1.0, spec_rmse_ng = -1.0;
        FloatImage ng_comb, ng_spec;
        if (ambient_gi) {
            ng_spec = draw(*ambient_gi, RenderOutput::IndirectSpecular);
            ng_comb = lightmap_in ? with_specular(ps_comb, ps_spec, ng_spec) : draw(*ambient_gi, RenderOutput::Combined);
            s_spec_ng = ssim_luminance(ng_comb, ps_comb);
            spec_rmse_ng = rel_rmse(ng_spec, ps_spec);
            renderer.set_gi(nullptr);
        }
        // Against the path-traced truth: each candidate's combined image with the
        // same diffuse (ps_comb with its specular part swapped for the truth's).
        nlohmann::json truth_row;
        TruthScores t;
        if (specular_paths > 0) {
            const SpecularTruth truth = path_traced_specular(scene, renderer, cam, width, height, truth_options);
            const FloatImage truth_comb = with_specular(ps_comb, ps_spec, truth.specular);
            t.mean = mean_luminance(truth.specular);
            double noise = 0;
            for (double var : truth.variance) noise += var;
            t.rel_se = std::sqrt(noise / std::max<std::size_t>(truth.variance.size(), 1)) / std::max(t.mean, 1e-12);
            t.rmse_lightmap = rel_rmse_against_truth(lm_spec, truth);
            t.rmse_per_pixel = rel_rmse_against_truth(ps_spec, truth);
            t.ssim_lightmap = ssim_luminance(lm_spec_comb, truth_comb);
            t.ssim_per_pixel = ssim_luminance(ps_comb, truth_comb);
            if (ambient_gi) {
                t.rmse_no_gradient = rel_rmse_against_truth(ng_spec, truth);
                t.ssim_no_gradient = ssim_luminance(ng_comb, truth_comb);
            }
            t.ratio_lightmap = mean_luminance(lm_spec) / std::max(t.mean, 1e-12);
            t.ratio_per_pixel = mean_luminance(ps_spec) / std::max(t.mean, 1e-12);
            truth_ssim_min_lightmap = std::min(truth_ssim_min_lightmap, t.ssim_lightmap);
            truth_ssim_min_per_pixel = std::min(truth_ssim_min_per_pixel, t.ssim_per_pixel);
            truth_row = {{"paths_per_pixel", specular_paths}, {"seconds", truth.seconds}, {"mean_luminance", t.mean},
                         {"rms_std_error_over_mean", t.rel_se},
                         {"rel_rmse", {{"lightmap", t.rmse_lightmap}, {"per_pixel", t.rmse_per_pixel},
                                       {"no_gradient", t.rmse_no_gradient}}},
                         {"ssim_combined", {{"lightmap", t.ssim_lightmap}, {"per_pixel", t.ssim_per_pixel},
                                            {"no_gradient", t.ssim_no_gradient}}},
                         {"mean_ratio", {{"lightmap", t.ratio_lightmap}, {"per_pixel", t.ratio_per_pixel}}}};
            char no_gradient_rmse[48] = "", no_gradient_ssim[32] = "";
            if (ambient_gi) {
                std::snprintf(no_gradient_rmse, sizeof no_gradient_rmse, ", no gradient %.3f", t.rmse_no_gradient);
                std::snprintf(no_gradient_ssim, sizeof no_gradient_ssim, " / %.4f", t.ssim_no_gradient);
            }
            std::printf("view %zu: against the path-traced specular (%d paths/pixel, rel. SE %.3f, %.0f s): rel. RMSE "
                        "lightmap %.3f, per-pixel cones %.3f%s; combined SSIM %.4f / %.4f%s; mean ratio %.3f / %.3f\n",
                        v, specular_paths, t.rel_se, truth.seconds, t.rmse_lightmap, t.rmse_per_pixel, no_gradient_rmse,
                        t.ssim_lightmap, t.ssim_per_pixel, no_gradient_ssim, t.ratio_lightmap, t.ratio_per_pixel);
            write_image(out / cat("view", v, "_specular_truth_side_by_side.png"),
                        side_by_side({lm_spec, ps_spec, truth.specular, abs_difference(lm_spec, truth.specular, 4.0f),
                                      abs_difference(ps_spec, truth.specular, 4.0f)}),
                        2.0f);
        }
        const double m0 = mean_luminance(lm_ind), m1 = mean_luminance(px_ind);
        min_ssim = std::min(min_ssim, s_ind);
        sum_ssim += s_ind;
        min_spec_ssim = std::min(min_spec_ssim, s_spec);
        max_spec_rmse = std::max(max_spec_rmse, spec_rmse);
        const glm::vec3 f = pose.forward();
        csv << v << ",\"" << views[v].name << "\"," << pose.position.x << "," << pose.position.y << "," << pose.position.z
            << "," << f.x << "," << f.y << "," << f.z << "," << s_ind << "," << s_comb << "," << m0 << "," << m1 << ","
            << s_spec << "," << spec_rmse << "," << spec_ratio << "," << diff_rmse << "," << s_spec_ng << ","
            << spec_rmse_ng;
        for (double x : t.csv()) csv << "," << x;
        csv << "\n";
        nlohmann::json row = {{"view", v}, {"name", views[v].name},
                              {"eye", {pose.position.x, pose.position.y, pose.position.z}},
                              {"forward", {f.x, f.y, f.z}}, {"yfov_deg", glm::degrees(pose.yfov)},
                              {"ssim_indirect", s_ind}, {"ssim_combined", s_comb},
                              {"mean_indirect_luminance", {{"lightmap", m0}, {"per_pixel", m1}}},
                              {"specular", {{"ssim_combined", s_spec}, {"rel_rmse", spec_rmse}, {"mean_ratio", spec_ratio},
                                            {"mean_luminance_per_pixel", mean_luminance(ps_spec)}}},
                              {"diffuse_rel_rmse", diff_rmse}};
        if (ambient_gi) row["specular_no_gradient"] = {{"ssim_combined", s_spec_ng}, {"rel_rmse", spec_rmse_ng}};
        if (!truth_row.is_null()) row["specular_truth"] = truth_row;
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
    if (specular_paths > 0)
        j["specular_truth_ssim_combined_min"] = {{"lightmap", truth_ssim_min_lightmap}, {"per_pixel", truth_ssim_min_per_pixel}};
    if (lightmap_in) j["lightmap_in"] = *args.get("--lightmap-in"), j["direction_in"] = *args.get("--direction-in");
    j["metric"] = "SSIM of luminance (8x8 windows, stride 4, range of the per-pixel image), indirect AOV: lightmap GI "
                  "(view: specular A retraced for each view; directional: evaluated per pixel from A and u) vs "
                  "screen-vct per-pixel cones of the same volume. specular.*: the combined image with the lightmap's "
                  "diffuse and its specular part vs the same diffuse with the specular cone traced per pixel; rel_rmse "
                  "of the specular AOV's luminance over its per-pixel mean; specular_truth.*: the same candidates against the "
                  "specular part path-traced per pixel (Fresnel x the mean luminance over the specular cone's cap), "
                  "rel_rmse with the truth's noise taken out";
    std::ofstream(out / "views.json") << j.dump(2) << '\n';
    std::printf("SSIM indirect: min %.4f, mean %.4f over %zu views (paper: > 0.93); specular (%s) alone: combined SSIM "
                "min %.4f (target 0.95), rel. RMSE max %.3f; wrote %s/views.json\n",
                min_ssim, sum_ssim / views.size(), views.size(), to_string(bake.specular), min_spec_ssim, max_spec_rmse,
                out.c_str());
    if (specular_paths > 0)
        std::printf("against the path-traced specular: combined SSIM min %.4f (lightmap), %.4f (per-pixel cones)\n",
                    truth_ssim_min_lightmap, truth_ssim_min_per_pixel);
    return 0;
}

}  // namespace lc
