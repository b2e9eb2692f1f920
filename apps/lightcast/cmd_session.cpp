// lightcast session: a scripted server-side session, frame by frame, no network.
#include "apps/common/cli_args.h"
#include "apps/common/gi_setup.h"
#include "apps/common/scene_setup.h"
#include "apps/common/session.h"
#include "apps/lightcast/commands.h"
#include "engine/log.h"

#include <cstdio>
#include <fstream>

namespace lc {

void add_session_options(ArgParser& args) {
    args.option("--fill-rows", "N", "fill budget: lightmap rows swept for stale texels per frame", "64")
        .option("--client-size", "WxH", "client resolution (the Cloud Baking GI map size)", "1920x1080")
        .option("--mark-size", "W", "width of the VRLM depth maps (height from the aspect)", "320")
        .option("--mark-reuse", "PIXELS", "a depth map kept from an earlier frame serves a camera turned by at most\n"
                "PIXELS of its pixels (and moved by at most a quarter of the depth bias); 0 = draw every map", "0.25")
        .option("--mark-cull", "on|off", "marking visits only the 8x8 tiles of surface texels in the fill rows or that\n"
                "a camera may see (in its frustum, not behind its depth map); off: every surface texel\n"
                "(the marks are the same)", "on")
        .flag("--no-depth-prepass", "the Cloud Baking GI map without its depth pre-pass (every covered fragment\n"
              "traces its cones, as before the pre-pass existed)");
}

SessionOptions session_options_from_args(const ArgParser& args) {
    SessionOptions o;
    o.bake = bake_options_from_args(args);
    o.fill_rows_per_frame = parse_int("--fill-rows", args.require("--fill-rows"), 1, 16384);
    std::tie(o.client_width, o.client_height) = parse_size("--client-size", args.require("--client-size"));
    o.bake.marker.depth_width = parse_int("--mark-size", args.require("--mark-size"), 16, 4096);
    o.bake.marker.reuse_pixels = parse_float("--mark-reuse", args.require("--mark-reuse"));
    if (!(o.bake.marker.reuse_pixels >= 0.0f && o.bake.marker.reuse_pixels <= 16.0f))
        throw UsageError("--mark-reuse " + args.require("--mark-reuse") + ": expected 0 to 16 depth-map pixels");
    o.bake.marker.cull_tiles = parse_either("--mark-cull", args.require("--mark-cull"), "on", "off");
    o.baseline_depth_prepass = !args.has("--no-depth-prepass");
    return o;
}

int run_session_command(int argc, char** argv) {
    ArgParser args("lightcast session [options] --script SESSION.json [--out DIR]",
                   "Runs a server-side session frame by frame without a network: the script's camera path\n"
                   "(keyframes or poses with timestamps) and timed light events drive the update scheduler\n"
                   "(mode vrlm) or the Cloud Baking baseline, which recomputes a screen-space GI map at the\n"
                   "client resolution every frame (mode cloud-baking). Writes frames.csv and frames.json\n"
                   "(strategy, marked texels, per-stage CPU/GPU ms per frame) and the lightmaps of the\n"
                   "script's \"dump\" frames. The script format is in docs/vrlm.md.");
    add_scene_options(args);
    add_gl_option(args);
    add_gi_options(args);
    add_session_options(args);
    args.option("--script", "SESSION.json", "the session script")
        .option("--mode", "vrlm|cloud-baking", "ours, or the Cloud Baking baseline", "vrlm")
        .option("--out", "DIR", "output folder", "session-out");
    if (!args.parse(argc, argv)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    const SessionScript script = load_session_script(args.require("--script"));
    SessionOptions options = session_options_from_args(args);
    const std::string mode = args.require("--mode");
    if (mode == "cloud-baking") options.mode = SessionMode::CloudBaking;
    else if (mode != "vrlm") throw UsageError("--mode " + mode + ": expected vrlm or cloud-baking");
    const std::filesystem::path out = args.require("--out");
    std::filesystem::create_directories(out);
    options.dump_dir = out;

    Scene scene = load_scene_from_args(args);
    atlas_for_lightmap(scene, options.bake.lightmap);
    auto context = create_context_from_args(args);

    const SessionResult result = run_session(scene, script, options, [](int done, int total) {
        if (done % 25 == 0 || done == total) log_info("session: frame ", done, " of ", total);
    });
    write_session_csv(result, out / "frames.csv");
    std::ofstream(out / "frames.json") << session_json(result).dump(1) << '\n';
    double gpu = 0.0;
    for (const FrameRow& r : result.rows) gpu += r.gi_gpu_ms();
    std::printf("wrote %s/frames.csv and frames.json: %zu frames (%s), GI GPU %.0f ms in all\n", out.c_str(),
                result.rows.size(), mode.c_str(), gpu);
    return 0;
}

}  // namespace lc
