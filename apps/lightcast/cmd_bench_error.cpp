// lightcast bench error: a VCT lightmap against the path-traced reference
// (`bake --reference`), on the texels the reference holds values for, in all
// and per surface class; optionally directional specular's gradient against a
// reference gradient (a converged refined bake's).
#include "apps/common/cli_args.h"
#include "apps/common/gi_setup.h"
#include "apps/common/scene_setup.h"
#include "engine/image_io.h"
#include "engine/log.h"
#include "gi/lightmap_error.h"
#include "gi/reference_cache.h"
#include "gi/reference_tracer.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

namespace lc {
namespace {

// The reference's surface classes: derived from --scene when given (atlased
// for the reference's resolution, as the bakes do), else read from the class
// map beside it (REF.classes.png), else none.
std::optional<std::vector<std::uint8_t>> surface_classes(const ArgParser& args, const std::string& ref_path, int size) {
    if (args.has("--scene")) {
        Scene scene = load_scene_from_args(args);
        atlas_for_lightmap(scene, size);
        return reference_surface_classes(scene, size);
    }
    const std::filesystem::path beside = class_map_path(ref_path);
    if (!std::filesystem::exists(beside)) return std::nullopt;
    std::vector<std::uint8_t> classes = read_class_map(beside, size);
    if (!class_map_has_enclosure(classes))
        log_warn(beside.string(), " predates the enclosed / not_enclosed classes; give --scene to derive them");
    return classes;
}

void print_error(const char* what, const LightmapError& e) {
    std::printf("%-12s %7zu texels: RMSE %.6g (%.4f of the mean %.6g; noise-corrected %.6g, %.4f), mean relative error "
                "%.4f, max %.6g, bias %+.6g, mean ratio %.4f\n",
                what, e.compared, e.rmse, e.relative_rmse, e.mean_reference, e.rmse_noise_corrected,
                e.relative_rmse_noise_corrected, e.mean_relative, e.max_abs, e.bias, e.mean_ratio);
}

}  // namespace

int run_bench_error(int argc, char** argv) {
    ArgParser args("lightcast bench error --vct LM.exr --reference REF.exr [options]",
                   "Error of a lightmap's diffuse part (luminance of RGB = indirect irradiance / pi) against\n"
                   "the reference from 'lightcast bake --reference' of the same scene and --lightmap, over\n"
                   "the texels where the reference holds a value (its A >= 0): RMSE, the RMSE with the\n"
                   "reference's own noise taken out (A = its SE), mean relative error (denominator\n"
                   "max(reference, floor), floor = FRACTION x mean reference), max error, bias, mean ratio;\n"
                   "and the same per surface class (up, down, vertical; interior, exterior; enclosed,\n"
                   "not_enclosed: docs/reference.md) when the classes are known: from --scene (with the\n"
                   "scene flags of the bakes), else REF.classes.png.\n"
                   "With --vct-direction and --reference-direction (and --scene, for the normals): directional\n"
                   "specular's gradient u against a reference u, e.g. 'bake --specular directional\n"
                   "--refine-seconds T' run until converged (docs/refinement.md): RMS of the difference along and\n"
                   "across the normal, and the client's specular (32 cosine-distributed reflection directions per\n"
                   "texel, anchored at the reference's luminance) as a relative RMS, beside that of u = 0.\n"
                   "--map MAP.exr: where the error lies, as a lightmap of the signed relative error (R: too\n"
                   "bright, B: too dark, 1 = 100 %) to see on the scene with 'lightcast render --gi lightmap\n"
                   "--lightmap-in MAP.exr --aov irradiance'.");
    add_scene_options(args);
    args.option("--vct", "LM.exr", "the lightmap to measure ('lightcast bake --out')")
        .option("--reference", "REF.exr", "the reference ('lightcast bake --reference --out')")
        .option("--floor", "FRACTION", "relative-error floor as a fraction of the mean reference", "0.01")
        .option("--vct-direction", "U.exr", "the gradient texture to measure ('bake --specular directional': LM.direction.exr)")
        .option("--reference-direction", "U.exr", "the reference gradient (a converged refined bake's LM.direction.exr)")
        .option("--specular-tan", "X", "the caps' tan(half angle) for the client's specular (roughness^2; 0.05..1)", "0.25")
        .option("--json", "OUT.json", "also write the numbers as JSON")
        .option("--map", "MAP.exr", "also write the signed relative error per texel as a lightmap (R too bright, B too dark)");
    if (!args.parse(argc, argv, 2)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    const std::string vct_path = args.require("--vct"), ref_path = args.require("--reference");
    const float tan_half = parse_float("--specular-tan", args.require("--specular-tan"));
    if (args.has("--vct-direction") || args.has("--reference-direction")) {
        if (!args.has("--vct-direction") || !args.has("--reference-direction"))
            throw UsageError("--vct-direction and --reference-direction go together");
        if (!args.has("--scene")) throw UsageError("--vct-direction needs --scene (the texels' normals)");
        if (!(tan_half >= 0.05f && tan_half <= 1.0f)) throw UsageError("--specular-tan must be in [0.05, 1]");
    }
    if (auto map = args.get("--map"); map && std::filesystem::path(*map).extension() != ".exr")
        throw UsageError("--map " + *map + ": the map is a lightmap, write it as .exr");
    LightmapErrorOptions options;
    options.floor_fraction = parse_float("--floor", args.require("--floor"));
    if (!(options.floor_fraction >= 0.0)) throw UsageError("--floor must be >= 0");
    const FloatImage vct = read_exr(vct_path), ref = read_exr(ref_path);
    if (vct.width != ref.width || vct.height != ref.height)
        throw UsageError(vct_path + " is " + std::to_string(vct.width) + "x" + std::to_string(vct.height) + " but " +
                         ref_path + " is " + std::to_string(ref.width) + "x" + std::to_string(ref.height) +
                         ": bake both with the same --lightmap");
    if (ref.width != ref.height) throw UsageError(ref_path + " is not square: is it a lightmap?");
    const std::vector<std::uint8_t> mask = reference_mask(ref);
    // A reference marks texels without a value with A = -1; a VCT lightmap
    // (A = specular luminance >= 0) given by mistake has none.
    if (std::all_of(mask.begin(), mask.end(), [](std::uint8_t m) { return m != 0; }))
        log_warn(ref_path, ": every texel has A >= 0; is it really from 'lightcast bake --reference'?");
    const LightmapError e = lightmap_error(vct, ref, mask, options);
    if (e.compared == 0) throw std::runtime_error(ref_path + ": no texel with a value (A >= 0); is it a reference?");
    nlohmann::json j = lightmap_error_json(e);
    j["vct"] = vct_path;
    j["reference"] = ref_path;
    print_error("all", e);
    if (e.non_finite) std::printf("%zu texels skipped: NaN/Inf\n", e.non_finite);
    if (auto path = args.get("--map")) {
        write_image(*path, lightmap_error_map(vct, ref, mask, e.floor));
        std::printf("wrote %s (signed relative error: R too bright, B too dark; render --gi lightmap --lightmap-in %s "
                    "--aov irradiance)\n",
                    path->c_str(), path->c_str());
    }
    if (const auto classes = surface_classes(args, ref_path, ref.width)) {
        const std::vector<ClassError> per_class = lightmap_error_by_class(vct, ref, mask, *classes, options);
        j["classes"] = class_errors_json(per_class);
        for (const ClassError& c : per_class) {
            if (c.error.compared > 0 && c.error.mean_reference < c.error.floor) {
                // Ratios to a truth of about 0 say nothing (Conference's outer faces: ~35,000).
                std::printf("%-12s %7zu texels: truth about 0 (mean reference %.3g, under the floor %.3g): VCT mean %.6g, "
                            "RMSE %.6g\n",
                            c.name, c.error.compared, c.error.mean_reference, c.error.floor, c.error.mean_test, c.error.rmse);
                continue;
            }
            print_error(c.name, c.error);
        }
    }
    if (args.has("--vct-direction") || args.has("--reference-direction")) {
        const std::string test_path = args.require("--vct-direction"), ref_dir_path = args.require("--reference-direction");
        const FloatImage test_u = read_exr(test_path), ref_u = read_exr(ref_dir_path);
        for (const auto& [path, img] : {std::pair(test_path, &test_u), std::pair(ref_dir_path, &ref_u)})
            if (img->width != ref.width || img->height != ref.height)
                throw UsageError(path + " is " + std::to_string(img->width) + "x" + std::to_string(img->height) +
                                 ", the reference " + std::to_string(ref.width) + "x" + std::to_string(ref.height));
        Scene scene = load_scene_from_args(args);
        atlas_for_lightmap(scene, ref.width);
        std::vector<DirectionTexel> texels;
        for (const ReferenceTexel& t : reference_texels(scene, ref.width)) texels.push_back({t.x, t.y, t.normal});
        const DirectionError d = direction_error(test_u, ref_u, ref, mask, texels, tan_half);
        if (d.compared == 0) throw std::runtime_error("no texel to compare the gradients on (same scene and --lightmap?)");
        j["direction"] = direction_error_json(d);
        j["direction"]["vct"] = test_path;
        j["direction"]["reference"] = ref_dir_path;
        std::printf("%-12s %7zu texels: u - reference u along the normal RMS %.4f (mean %+.4f), across RMS %.4f; mean |u| "
                    "%.4f against %.4f; client specular (caps of tan %.2f) relative RMS %.4f (u = 0: %.4f)\n",
                    "direction", d.compared, d.along_rms, d.along_bias, d.across_rms, d.mean_test_length,
                    d.mean_reference_length, d.tan_half, d.specular_relative_rmse, d.no_gradient_relative_rmse);
    }
    if (auto path = args.get("--json")) {
        std::ofstream f(*path);
        f << j.dump(2) << '\n';
        if (!f) throw std::runtime_error(*path + ": cannot write");
    }
    return 0;
}

}  // namespace lc
