// lightcast bench sweep: speed against error. One-at-a-time sweeps of the GI
// settings around the defaults (voxels, diffuse cones, bounces, lightmap
// resolution, encoder CRF), each point timed (full update and a camera-move
// frame) and measured against the path-traced reference lightmap and a
// rendered view lit by that reference. Writes sweep.csv, sweep.json and
// pareto.svg.
#include "apps/common/cli_args.h"
#include "apps/common/experiments.h"
#include "apps/common/gi_setup.h"
#include "apps/common/scene_setup.h"
#include "apps/lightcast/commands.h"
#include "engine/direct_renderer.h"
#include "engine/gpu_scene.h"
#include "engine/log.h"
#include "gi/dead_reckoning.h"
#include "gi/gi_sources.h"
#include "gi/lightmap_error.h"
#include "gi/reference_cache.h"
#include "gi/reference_tracer.h"
#include "gi/update_scheduler.h"
#include "gi/vrlm_marker.h"
#include "streaming/lightmap_codec.h"
#ifdef LC_HAVE_H264_DECODER
#include "streaming/h264_decoder.h"
#endif

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>

namespace lc {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

struct Setting {
    std::string group;   // "default", "voxels", "cones", "step", "bounces", "lightmap", "crf"
    int lightmap = 512, voxels = 128, cones = 6, bounces = 1;
    float step = ConeOptions{}.step;   // cone march step, fraction of the footprint
    int crf = -1;        // >= 0: an encoder point (error of the default lightmap as a client decodes it)
    std::string label() const {
        if (group == "crf") return cat("crf ", crf);
        if (group == "voxels") return cat(voxels, "^3");
        if (group == "cones") return cat(cones, " cones");
        if (group == "step") return cat("step ", step);
        if (group == "bounces") return cat(bounces, " bounce", bounces > 1 ? "s" : "");
        if (group == "lightmap") return cat(lightmap, "^2");
        return cat("default (", lightmap, "^2 ", voxels, "^3 ", cones, " cones ", bounces, " b.)");
    }
};

struct Row {
    Setting s;
    double full_cpu = 0, full_gpu = 0, full_wall = 0, frame_cpu = 0, frame_gpu = 0;
    nlohmann::json stages = nlohmann::json::object();
    LightmapError err;
    std::vector<ClassError> class_err;   // per surface class, against the same reference
    LightmapError codec_vs_vct;   // crf points: the decoded (or quantised) lightmap against the unencoded one
    double ssim_indirect = 0, ssim_combined = 0;
    double codec_ssim_indirect = -1, codec_ssim_combined = -1;   // crf points: the decoded lightmap's view vs the unencoded one's
    double key_bytes = 0, p_bytes = 0, encode_ms = 0;
    std::size_t valid_texels = 0;
};

double sum_ms(const std::map<std::string, StageTime>& stages, bool gpu) {
    double t = 0;
    for (const auto& [name, s] : stages) t += gpu ? s.gpu_ms : s.cpu_ms;
    return t;
}

#ifdef LC_HAVE_H264_DECODER
constexpr bool kDecodes = true;   // CRF points: the key frame as a client decodes it (decoded_key_frame)
#else
constexpr bool kDecodes = false;   // built without libavcodec: the quantised lightmap stands in

// The lightmap as the client gets it without H.264 loss: tone curve, 8 bits,
// BT.709 4:2:0 and back.
FloatImage quantised(const FloatImage& lm, const ToneCurve& curve) {
    const ByteImage frame = pack_lightmap(lm, curve);
    const Yuv420 yuv = rgb_to_yuv420(frame);
    const ByteImage back = yuv420_to_rgb(yuv.y.data(), yuv.width, yuv.u.data(), yuv.width / 2, yuv.v.data(),
                                         yuv.width / 2, yuv.width, yuv.height);
    return unpack_lightmap(back, curve);
}
#endif

// The reference of one resolution: the --reference file (classes beside it
// or derived from the scene), or traced through the cache.
struct SweepReference {
    FloatImage lightmap;
    std::vector<std::uint8_t> classes;
    nlohmann::json info;
};

SweepReference reference_from_file(const std::string& path, const Scene& atlased, int n) {
    SweepReference r;
    r.lightmap = read_exr(path);
    if (r.lightmap.width != n || r.lightmap.height != n)
        throw UsageError(cat(path, " is ", r.lightmap.width, "x", r.lightmap.height, " but --lightmap is ", n));
    const std::filesystem::path beside = class_map_path(path);
    if (std::filesystem::exists(beside)) r.classes = read_class_map(beside, n);
    if (!class_map_has_enclosure(r.classes)) r.classes = reference_surface_classes(atlased, n);   // none, or an old map
    r.info = {{"file", path}};
    return r;
}

SweepReference traced_reference(const Scene& atlased, ReferenceOptions options, int n,
                                const std::optional<std::filesystem::path>& cache_dir) {
    options.lightmap = n;
    ReferenceResult traced = acquire_reference(atlased, options, cache_dir);
    SweepReference r{std::move(traced.lightmap), std::move(traced.classes), reference_stats_json(traced.stats)};
    if (cache_dir) r.info["cache"] = ReferenceCache(*cache_dir).image_path(reference_cache_key(atlased, options)).string();
    return r;
}

}  // namespace

int run_bench_sweep(int argc, char** argv) {
    ArgParser args("lightcast bench sweep [options] --out DIR",
                   "Speed against error: one-at-a-time sweeps around the default settings (voxels, diffuse\n"
                   "cones, the cones' march step, bounces, lightmap resolution, encoder CRF). The path-traced reference lightmap\n"
                   "('bake --reference') is computed once per lightmap resolution, converged to --target-rel-se\n"
                   "and cached (or read with --reference for the default one). Each point: full-update time (bake stages, CPU and GPU ms), the mean\n"
                   "time of --frames camera-move frames (UpdateScheduler + run_frame), error against the\n"
                   "reference (RMSE, relative RMSE, both also with the reference's noise taken out, mean\n"
                   "relative error, mean ratio over the reference's valid texels, in all and per surface class:\n"
                   "up, down, vertical, interior, exterior, enclosed, not_enclosed) and\n"
                   "SSIM of a rendered view (indirect AOV and combined, diffuse part only: A = 0 in both) lit\n"
                   "by the point's lightmap against the same view lit by the reference. CRF points: bytes per\n"
                   "key / P frame of the default lightmap, the error and SSIM of its key frame as a client decodes\n"
                   "it (H.264 at that CRF, 4:2:0, 8 bits, the tone curve; in a build without libavcodec, the error\n"
                   "of the quantised lightmap without the H.264 loss, the same for every CRF, and the default's SSIM).\n"
                   "Writes sweep.csv, sweep.json and pareto.svg (relative RMSE against full-update GPU time).");
    add_scene_options(args);
    add_gl_option(args);
    add_camera_options(args);
    args.option("--lightmap", "N", "default lightmap resolution", "512")
        .option("--default-voxels", "V", "default voxel resolution", "128")
        .option("--default-cones", "C", "default diffuse cone count", "6")
        .option("--default-bounces", "B", "default bounce count", "3")
        .option("--voxels", "LIST", "voxel resolutions swept ('' or 'none' to skip)", "64,128,256")
        .option("--cones", "LIST", "diffuse cone counts swept", "4,6,9,16")
        .option("--cone-steps", "LIST", "cone march steps swept, fractions of the footprint (0.1..2; 'none' to skip)",
                "0.75,1")
        .option("--bounces", "LIST", "bounce counts swept", "1,2,3,4")
        .option("--lightmaps", "LIST", "lightmap resolutions swept", "256,512,1024")
        .option("--crf", "LIST", "encoder CRF values", "12,18,24,30")
        .option("--reference", "REF.exr", "reference at the default --lightmap ('bake --reference'); else traced");
    add_reference_sampling_options(args);
    args.option("--frames", "N", "camera-move frames timed per point", "3")
        .option("--size", "WxH", "size of the rendered view for SSIM", "480x270")
        .option("--out", "DIR", "output folder", "bench-sweep");
    if (!args.parse(argc, argv, 2)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    auto list = [&](const char* flag, int lo, int hi) {
        const std::string v = args.require(flag);
        return (v == "none" || v == "-") ? std::vector<int>{} : parse_int_list(flag, v, lo, hi);
    };
    Setting def;
    def.group = "default";
    def.lightmap = parse_int("--lightmap", args.require("--lightmap"), 16, 8192);
    def.voxels = parse_int("--default-voxels", args.require("--default-voxels"), 8, 512);
    def.cones = parse_int("--default-cones", args.require("--default-cones"), 1, 32);
    def.bounces = parse_int("--default-bounces", args.require("--default-bounces"), 1, 16);
    std::vector<Setting> settings{def};
    for (int v : list("--voxels", 8, 512)) {
        if (v & (v - 1)) throw UsageError("--voxels: each value must be a power of two");
        if (v != def.voxels) { Setting s = def; s.group = "voxels"; s.voxels = v; settings.push_back(s); }
    }
    for (int c : list("--cones", 1, 32))
        if (c != def.cones) { Setting s = def; s.group = "cones"; s.cones = c; settings.push_back(s); }
    if (const std::string steps = args.require("--cone-steps"); steps != "none" && steps != "-" && !steps.empty())
        for (float f : parse_float_list("--cone-steps", steps, 0.1f, 2.0f))
            if (f != def.step) { Setting s = def; s.group = "step"; s.step = f; settings.push_back(s); }
    for (int b : list("--bounces", 1, 16))
        if (b != def.bounces) { Setting s = def; s.group = "bounces"; s.bounces = b; settings.push_back(s); }
    for (int n : list("--lightmaps", 16, 8192)) {
        if (n % 2) throw UsageError("--lightmaps: each value must be even");
        if (n != def.lightmap) { Setting s = def; s.group = "lightmap"; s.lightmap = n; settings.push_back(s); }
    }
    for (int q : list("--crf", 0, 51)) { Setting s = def; s.group = "crf"; s.crf = q; settings.push_back(s); }
    const int frames = parse_int("--frames", args.require("--frames"), 1, 1000);
    const auto [width, height] = parse_size("--size", args.require("--size"));
    const ReferenceOptions ref_options = reference_sampling_from_args(args);
    const auto cache_dir = reference_cache_from_args(args);
    const std::filesystem::path out = args.require("--out");
    std::filesystem::create_directories(out);

    const Scene base = load_scene_from_args(args);
    const Camera camera = camera_from_args(args, base);
    auto context = create_context_from_args(args, width, height);
    const float aspect = float(width) / height;
    const float radius = base.bounds().radius();
    const glm::vec3 right = glm::normalize(glm::cross(camera.forward, camera.up));
    auto moving_pose = [&](int f) {
        return pose_looking_at(f / 30.0, camera.position + right * (0.01f * radius * f),
                               camera.position + camera.forward * radius + right * (0.03f * radius * f), camera.yfov,
                               aspect);
    };

    std::set<int> resolutions;
    for (const Setting& s : settings) resolutions.insert(s.lightmap);
    // The default resolution first, so its CRF points follow its default point.
    std::vector<int> order{def.lightmap};
    for (int n : resolutions) if (n != def.lightmap) order.push_back(n);

    std::vector<Row> rows;
    nlohmann::json references = nlohmann::json::object();
    const auto t_all = Clock::now();
    for (int n : order) {
        Scene scene = base;
        atlas_for_lightmap(scene, n);
        const auto ref_path = args.get("--reference");
        const SweepReference reference = ref_path && n == def.lightmap ? reference_from_file(*ref_path, scene, n)
                                                                       : traced_reference(scene, ref_options, n, cache_dir);
        const FloatImage& ref = reference.lightmap;
        if (!ref_path || n != def.lightmap) write_image(out / cat("reference_", n, ".exr"), ref);
        references[std::to_string(n)] = reference.info;
        const std::vector<std::uint8_t> mask = reference_mask(ref);

        GpuScene gpu(scene);
        DirectRenderer renderer(gpu, {1024});
        const LightmapGi ref_gi(renderable_reference(ref));
        renderer.set_gi(&ref_gi);
        renderer.set_output(RenderOutput::Indirect);
        const FloatImage ref_indirect = renderer.render(camera, width, height);
        renderer.set_output(RenderOutput::Combined);
        const FloatImage ref_combined = renderer.render(camera, width, height);
        if (n == def.lightmap) write_image(out / "view_reference_indirect.png", ref_indirect, 2.0f);

        // The view lit by `lm` (diffuse part only): indirect AOV and combined.
        struct View {
            FloatImage indirect, combined;
        };
        const auto render_view = [&](const FloatImage& lm) {
            const LightmapGi gi(without_specular(lm));
            renderer.set_gi(&gi);
            View v;
            renderer.set_output(RenderOutput::Indirect);
            v.indirect = renderer.render(camera, width, height);
            renderer.set_output(RenderOutput::Combined);
            v.combined = renderer.render(camera, width, height);
            renderer.set_gi(nullptr);
            return v;
        };
        View default_view;

        FloatImage default_lm;
        FloatImage moved_lm;
        for (const Setting& s : settings) {
            if (s.lightmap != n || s.crf >= 0) continue;
            Row row;
            row.s = s;
            log_info("bench sweep: ", s.label());
            BakeOptions bo;
            bo.lightmap = n;
            bo.voxels = s.voxels;
            bo.cones.diffuse_cones = s.cones;
            bo.cones.step = s.step;
            bo.bounces = s.bounces;
            bo.camera_position = camera.position;
            auto baker = std::make_unique<LightmapBaker>(gpu, renderer.lights(), bo);
            const auto t0 = Clock::now();
            const BakeStats stats = baker->bake();
            row.full_wall = ms_since(t0);
            row.full_cpu = sum_ms(stats.stages, false);
            row.full_gpu = sum_ms(stats.stages, true);
            row.valid_texels = stats.valid_texels;
            for (const auto& [name, t] : stats.stages) row.stages[name] = {{"cpu_ms", t.cpu_ms}, {"gpu_ms", t.gpu_ms}};
            const FloatImage lm = baker->read_lightmap();
            row.err = lightmap_error(lm, ref, mask);
            row.class_err = lightmap_error_by_class(lm, ref, mask, reference.classes);
            {
                View v = render_view(lm);
                row.ssim_indirect = ssim_luminance(v.indirect, ref_indirect);
                row.ssim_combined = ssim_luminance(v.combined, ref_combined);
                if (s.group == "default") {
                    write_image(out / "view_default_indirect.png", v.indirect, 2.0f);
                    default_view = std::move(v);
                }
            }
            // Camera-move frames through the scheduler, as a session runs them.
            UpdateScheduler scheduler({n, 64, 0, bo.specular == SpecularMode::View});
            scheduler.plan({true, false, false});   // the scene load: bake() did it
            DeadReckoning reckoning;
            reckoning.add(moving_pose(0));
            for (int f = 1; f <= frames; ++f) {
                const CameraPose pose = moving_pose(f);
                reckoning.add(pose);
                const auto predicted = reckoning.predict();
                const FramePlan plan = scheduler.plan({false, true, false});
                const FrameStats fs = baker->run_frame(plan, {pose, predicted[0], predicted[1]});
                row.frame_cpu += sum_ms(fs.stages, false) / frames;
                row.frame_gpu += sum_ms(fs.stages, true) / frames;
            }
            if (s.group == "default") {
                default_lm = lm;
                moved_lm = baker->read_lightmap();
            }
            std::printf("%-44s full %8.0f ms GPU (%8.0f CPU), frame %7.1f ms GPU, rel. RMSE %.3f, bias %+.4f, "
                        "SSIM indirect %.4f\n",
                        s.label().c_str(), row.full_gpu, row.full_cpu, row.frame_gpu, row.err.relative_rmse,
                        row.err.bias, row.ssim_indirect);
            std::fflush(stdout);
            rows.push_back(row);
            baker.reset();
            if (s.group == "default") {
                // The encoder points: the default lightmap through the stream's codec.
                const Row d = rows.back();   // a copy: rows grows below
                const ToneCurve curve = fit_tone_curve(default_lm);
#ifndef LC_HAVE_H264_DECODER
                // No decoder: every CRF point gets the quantised lightmap's error.
                const FloatImage q = quantised(default_lm, curve);
                const LightmapError qerr = lightmap_error(q, ref, mask);
                const std::vector<ClassError> qclass = lightmap_error_by_class(q, ref, mask, reference.classes);
                const LightmapError qvct = lightmap_error(q, default_lm, mask);
#endif
                for (const Setting& c : settings) {
                    if (c.crf < 0) continue;
                    Row r = d;
                    r.s = c;
                    CodecOptions co;
                    co.crf = static_cast<float>(c.crf);
                    LightmapEncoder encoder(n, co, curve);
                    const auto te = Clock::now();
                    const std::vector<std::uint8_t> key = encoder.encode(default_lm, true);
                    r.key_bytes = key.size();
                    r.p_bytes = encoder.encode(moved_lm, false).size();
                    r.encode_ms = ms_since(te) / 2.0;
#ifndef LC_HAVE_H264_DECODER
                    r.err = qerr;
                    r.class_err = qclass;
                    r.codec_vs_vct = qvct;
#else
                    const FloatImage decoded = decoded_key_frame(key, curve);
                    r.err = lightmap_error(decoded, ref, mask);
                    r.class_err = lightmap_error_by_class(decoded, ref, mask, reference.classes);
                    r.codec_vs_vct = lightmap_error(decoded, default_lm, mask);
                    const View v = render_view(decoded);
                    r.ssim_indirect = ssim_luminance(v.indirect, ref_indirect);
                    r.ssim_combined = ssim_luminance(v.combined, ref_combined);
                    r.codec_ssim_indirect = ssim_luminance(v.indirect, default_view.indirect);
                    r.codec_ssim_combined = ssim_luminance(v.combined, default_view.combined);
                    write_image(out / cat("view_crf", c.crf, "_indirect.png"), v.indirect, 2.0f);
#endif
                    r.full_wall += r.encode_ms;
                    r.full_cpu += r.encode_ms;
                    r.frame_cpu += r.encode_ms;
                    std::printf("%-44s key frame %8.0f B, P frame (camera move) %8.0f B, encode %.1f ms, "
                                "codec rel. RMSE vs the unencoded lightmap %.4f (%s), rel. RMSE vs the reference %.4f",
                                c.label().c_str(), r.key_bytes, r.p_bytes, r.encode_ms, r.codec_vs_vct.relative_rmse,
                                kDecodes ? "decoded key frame" : "quantised, no H.264 loss", r.err.relative_rmse);
                    if (kDecodes)
                        std::printf(", SSIM indirect %.4f (vs the unencoded lightmap's view %.4f)", r.ssim_indirect,
                                    r.codec_ssim_indirect);
                    std::printf("\n");
                    rows.push_back(r);
                }
            }
        }
    }

    // Outputs.
    std::vector<double> xs, ys;
    for (const Row& r : rows) {
        xs.push_back(r.s.crf >= 0 ? 1e300 : r.full_gpu);   // the front is over GI settings
        ys.push_back(r.s.crf >= 0 ? 1e300 : r.err.relative_rmse);
    }
    const std::vector<std::size_t> front = pareto_front(xs, ys);
    std::ofstream csv(out / "sweep.csv");
    csv << "group,label,lightmap,voxels,cones,cone_step,bounces,crf,valid_texels,full_update_cpu_ms,full_update_gpu_ms,"
           "full_update_wall_ms,frame_cpu_ms,frame_gpu_ms,rmse,relative_rmse,rmse_noise_corrected,"
           "relative_rmse_noise_corrected,mean_relative_error,bias,mean_ratio,mean_reference,mean_vct,ssim_indirect,ssim_combined,key_frame_bytes,p_frame_bytes,encode_ms,"
           "codec_relative_rmse,codec_ssim_indirect,codec_ssim_combined,pareto\n";
    nlohmann::json points = nlohmann::json::array();
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const Row& r = rows[i];
        const bool on_front = std::find(front.begin(), front.end(), i) != front.end();
        csv << r.s.group << ",\"" << r.s.label() << "\"," << r.s.lightmap << "," << r.s.voxels << "," << r.s.cones << ","
            << r.s.step << "," << r.s.bounces << "," << r.s.crf << "," << r.valid_texels << "," << r.full_cpu << "," << r.full_gpu << ","
            << r.full_wall << "," << r.frame_cpu << "," << r.frame_gpu << "," << r.err.rmse << "," << r.err.relative_rmse
            << "," << r.err.rmse_noise_corrected << "," << r.err.relative_rmse_noise_corrected << ","
            << r.err.mean_relative << "," << r.err.bias << "," << r.err.mean_ratio << "," << r.err.mean_reference << "," << r.err.mean_test
            << "," << r.ssim_indirect << "," << r.ssim_combined << "," << r.key_bytes << "," << r.p_bytes << ","
            << r.encode_ms << ",";
        if (r.s.crf >= 0) csv << r.codec_vs_vct.relative_rmse;   // empty for GI points
        csv << ",";
        if (r.codec_ssim_indirect >= 0) csv << r.codec_ssim_indirect << "," << r.codec_ssim_combined;
        else csv << ",";
        csv << "," << (on_front ? 1 : 0) << "\n";
        nlohmann::json p = {{"group", r.s.group}, {"label", r.s.label()}, {"lightmap", r.s.lightmap},
                            {"voxels", r.s.voxels}, {"cones", r.s.cones}, {"cone_step", r.s.step},
                            {"bounces", r.s.bounces}, {"valid_texels", r.valid_texels},
                            {"full_update", {{"cpu_ms", r.full_cpu}, {"gpu_ms", r.full_gpu}, {"wall_ms", r.full_wall},
                                             {"stages", r.stages}}},
                            {"camera_frame", {{"cpu_ms", r.frame_cpu}, {"gpu_ms", r.frame_gpu}}},
                            {"error", lightmap_error_json(r.err)},
                            {"classes", class_errors_json(r.class_err)},
                            {"ssim_indirect", r.ssim_indirect}, {"ssim_combined", r.ssim_combined},
                            {"pareto", on_front}};
        if (r.s.crf >= 0) {
            p["crf"] = r.s.crf;
            p["key_frame_bytes"] = r.key_bytes;
            p["p_frame_bytes"] = r.p_bytes;
            p["encode_ms"] = r.encode_ms;
            p["codec_error_vs_vct"] = lightmap_error_json(r.codec_vs_vct);
            if (kDecodes) p["codec_ssim_vs_vct"] = {{"indirect", r.codec_ssim_indirect}, {"combined", r.codec_ssim_combined}};
            p["note"] = kDecodes ? "error: the key frame as a client decodes it (H.264, 4:2:0, 8 bits, the tone curve)"
                                 : "error: tone curve + 8-bit + 4:2:0 without H.264 loss (built without libavcodec); "
                                   "the same for every crf";
        }
        points.push_back(p);
    }
    nlohmann::json j;
    j["scene"] = base.source;
    j["gl"] = context->describe();
    j["view"] = {{"camera", camera.name}, {"position", {camera.position.x, camera.position.y, camera.position.z}},
                 {"forward", {camera.forward.x, camera.forward.y, camera.forward.z}}, {"size", {width, height}}};
    j["defaults"] = {{"lightmap", def.lightmap}, {"voxels", def.voxels}, {"cones", def.cones}, {"cone_step", def.step},
                      {"bounces", def.bounces}};
    j["references"] = references;
    j["camera_frames_per_point"] = frames;
    j["points"] = points;
    nlohmann::json fr = nlohmann::json::array();
    for (std::size_t i : front) fr.push_back(rows[i].s.label());
    j["pareto_front"] = fr;
    j["pareto_axes"] = {{"x", "full_update.gpu_ms"}, {"y", "error.relative_rmse"}};
    j["notes"] = {
        "error: luminance of RGB over the reference's valid texels; the reference of each lightmap resolution is its own",
        "ssim: the view rendered with the point's lightmap vs with the reference lightmap (dilated, A = 0); both diffuse only",
        "camera_frame: mean of the camera-move frames (CameraOnly: marking + specular of visible texels); bounces and cones do not enter it",
        "on llvmpipe the GPU is the CPU: gpu_ms is wall time per stage"};
    j["seconds"] = ms_since(t_all) / 1000.0;
    std::ofstream(out / "sweep.json") << j.dump(2) << '\n';

    ScatterPlot plot;
    plot.title = "Speed against error: " + base.source;
    plot.x_label = "full-update GPU time, ms (log)";
    plot.y_label = "relative RMSE against the path-traced reference";
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const Row& r = rows[i];
        if (r.s.crf >= 0) continue;   // the default's GI time (error: the codec's, in the CSV)
        plot.points.push_back({r.s.group == "default" ? "default" : r.s.group,
                               r.s.group == "default" ? "default" : r.s.label(), r.full_gpu, r.err.relative_rmse,
                               r.s.group == "default"});
    }
    std::vector<double> px, py;
    for (const auto& p : plot.points) { px.push_back(p.x); py.push_back(p.y); }
    plot.front = pareto_front(px, py);
    write_scatter_plot(plot, out / "pareto.svg");
    std::printf("pareto front:");
    for (std::size_t i : front) std::printf(" [%s]", rows[i].s.label().c_str());
    std::printf("\nwrote %s/sweep.csv, sweep.json, pareto.svg (%zu points, %.0f s)\n", out.c_str(), rows.size(),
                j["seconds"].get<double>());
    return 0;
}

}  // namespace lc
