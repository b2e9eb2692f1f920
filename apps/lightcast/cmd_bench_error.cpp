// lightcast bench error: a VCT lightmap against the path-traced reference
// (`bake --reference`), on the texels the reference holds values for.
#include "apps/common/cli_args.h"
#include "engine/log.h"
#include "gi/lightmap_error.h"
#include "gi/reference_tracer.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>

namespace lc {

int run_bench_error(int argc, char** argv) {
    ArgParser args("lightcast bench error --vct LM.exr --reference REF.exr [options]",
                   "Error of a lightmap's diffuse part (luminance of RGB = indirect irradiance / pi) against\n"
                   "the reference from 'lightcast bake --reference' of the same scene and --lightmap, over\n"
                   "the texels where the reference holds a value (its A >= 0): RMSE, mean relative error\n"
                   "(denominator max(reference, floor), floor = FRACTION x mean reference), max error, bias.");
    args.option("--vct", "LM.exr", "the lightmap to measure ('lightcast bake --out')")
        .option("--reference", "REF.exr", "the reference ('lightcast bake --reference --out')")
        .option("--floor", "FRACTION", "relative-error floor as a fraction of the mean reference", "0.01")
        .option("--json", "OUT.json", "also write the numbers as JSON");
    if (!args.parse(argc, argv, 2)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    const std::string vct_path = args.require("--vct"), ref_path = args.require("--reference");
    LightmapErrorOptions options;
    options.floor_fraction = parse_float("--floor", args.require("--floor"));
    if (!(options.floor_fraction >= 0.0)) throw UsageError("--floor must be >= 0");
    const FloatImage vct = read_exr(vct_path), ref = read_exr(ref_path);
    if (vct.width != ref.width || vct.height != ref.height)
        throw UsageError(vct_path + " is " + std::to_string(vct.width) + "x" + std::to_string(vct.height) + " but " +
                         ref_path + " is " + std::to_string(ref.width) + "x" + std::to_string(ref.height) +
                         ": bake both with the same --lightmap");
    const std::vector<std::uint8_t> mask = reference_mask(ref);
    // A reference marks texels without a value with A = -1; a VCT lightmap
    // (A = specular luminance >= 0) given by mistake has none.
    if (std::all_of(mask.begin(), mask.end(), [](std::uint8_t m) { return m != 0; }))
        log_warn(ref_path, ": every texel has A >= 0; is it really from 'lightcast bake --reference'?");
    const LightmapError e = lightmap_error(vct, ref, mask, options);
    if (e.compared == 0) throw std::runtime_error(ref_path + ": no texel with a value (A >= 0); is it a reference?");
    const nlohmann::json j = {{"vct", vct_path}, {"reference", ref_path}, {"compared_texels", e.compared},
                              {"non_finite_texels", e.non_finite}, {"rmse", e.rmse}, {"relative_rmse", e.relative_rmse},
                              {"mean_relative_error", e.mean_relative}, {"max_abs_error", e.max_abs}, {"bias", e.bias},
                              {"mean_reference", e.mean_reference}, {"mean_vct", e.mean_test}, {"floor", e.floor}};
    if (auto path = args.get("--json")) {
        std::ofstream f(*path);
        f << j.dump(2) << '\n';
        if (!f) throw std::runtime_error(*path + ": cannot write");
    }
    std::printf("%zu texels compared: RMSE %.6g (%.4f of the mean %.6g), mean relative error %.4f, max error %.6g, "
                "bias %+.6g\n",
                e.compared, e.rmse, e.relative_rmse, e.mean_reference, e.mean_relative, e.max_abs, e.bias);
    if (e.non_finite) std::printf("%zu texels skipped: NaN/Inf\n", e.non_finite);
    return 0;
}

}  // namespace lc
