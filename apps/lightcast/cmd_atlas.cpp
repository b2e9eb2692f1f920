// lightcast atlas: lightmap UVs for a scene, written back out as glTF.
#include "apps/common/cli_args.h"
#include "apps/common/gi_setup.h"
#include "apps/common/progress.h"
#include "apps/common/scene_setup.h"
#include "apps/lightcast/commands.h"
#include "engine/atlas.h"
#include "engine/gltf_writer.h"
#include "engine/log.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>

namespace lc {

int run_atlas(int argc, char** argv) {
    ArgParser args("lightcast atlas [options] --out OUT.gltf",
                   "Gives every surface its own region of the lightmap atlas (TEXCOORD_1): keeps the\n"
                   "scene's TEXCOORD_1 when it is valid, otherwise makes charts of connected, nearly\n"
                   "coplanar triangles at one texel density and packs them with padding. Writes the\n"
                   "scene as glTF (OUT.gltf, OUT.bin, images as PNG) and an optional JSON report.");
    add_scene_options(args);
    args.option("--lightmap", "N", "lightmap resolution in texels (N x N)", "1024")
        .option("--padding", "P", "free texels between charts (>= 2 for bilinear sampling)", "2")
        .option("--max-chart-angle", "DEG", "largest normal deviation inside a chart", "40")
        .flag("--regenerate", "build a new atlas even when the scene's TEXCOORD_1 is valid")
        .option("--out", "OUT.gltf", "where to write the atlased scene")
        .option("--stats", "atlas.json", "write the atlas report (charts, utilization, overlap, padding...)");
    if (!args.parse(argc, argv)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    const std::string out = args.require("--out");
    AtlasOptions options;
    options.resolution = parse_int("--lightmap", args.require("--lightmap"), 8, 16384);
    options.padding = parse_int("--padding", args.require("--padding"), 0, 64);
    options.max_chart_angle_deg = parse_float("--max-chart-angle", args.require("--max-chart-angle"));
    options.keep_valid_uv1 = !args.has("--regenerate");
    ProgressReporter progress("atlas");
    options.progress = [&](const std::string& stage, float done) { progress(stage, done); };

    Scene scene = load_scene_from_args(args);
    const AtlasStats stats = atlas_scene(scene, options);
    write_gltf(scene, out);
    const nlohmann::json report = atlas_stats_json(stats);
    if (auto path = args.get("--stats")) {
        std::ofstream f(*path);
        f << report.dump(2) << '\n';
        if (!f) throw std::runtime_error(*path + ": cannot write");
    }
    std::printf("wrote %s: %s atlas %dx%d, %d charts, %zu triangles, utilization %.1f %%, "
                "%zu overlapping texels, min padding %d texels, %.3f texels per scene unit, %.2f s\n",
                out.c_str(), stats.generated ? "generated" : "kept the scene's", stats.resolution,
                stats.resolution, stats.charts, stats.triangles, stats.utilization * 100.0,
                stats.overlapping_texels, stats.min_padding_texels, stats.texels_per_meter, stats.seconds);
    return 0;
}

}  // namespace lc
