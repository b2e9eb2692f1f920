// lightcast bench web: the web client's cost (paper experiment 1). Serves the
// scene in process and runs the page in headless chromium at the given size,
// alternating lightmap sampling on and off every --switch seconds for
// --seconds, and reports mean frame time for both and their ratio. Software
// rendering here (SwiftShader): only the ratio carries over to a GPU.
#include "apps/common/cli_args.h"
#include "apps/common/gi_setup.h"
#include "apps/common/page_runner.h"
#include "apps/common/render_server.h"
#include "apps/common/scene_setup.h"
#include "apps/lightcast/commands.h"
#include "engine/log.h"

#include <glm/trigonometric.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>

namespace lc {

int run_bench_web(int argc, char** argv) {
    ArgParser args("lightcast bench web [options] --out DIR",
                   "The web client's frame time with lightmap sampling on and off in one run (headless\n"
                   "chromium on this machine: SwiftShader software rendering, so compare the ratio, not the\n"
                   "FPS). Starts measuring right after the first lightmap frame is decoded, while the stream\n"
                   "is still arriving (paper experiment 1). Writes DIR/web_fps.json.");
    add_scene_options(args);
    add_gl_option(args);
    add_camera_options(args);
    add_gi_options(args);
    args.option("--size", "WxH", "canvas size", "1920x1080")
        .option("--seconds", "S", "how long to measure", "20")
        .option("--node", "PATH", "the Node.js binary", "node")
        .option("--capture", "capture.mjs", "the page script", LIGHTCAST_SOURCE_DIR "/tests/web/capture.mjs")
        .option("--out", "DIR", "output folder");
    if (!args.parse(argc, argv, 2)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    const std::filesystem::path out = args.require("--out");
    const auto [width, height] = parse_size("--size", args.require("--size"));
    const int seconds = parse_int("--seconds", args.require("--seconds"), 1, 3600);
    std::filesystem::create_directories(out);

    Scene scene = load_scene_from_args(args);
    const Camera camera = camera_from_args(args, scene);
    RenderServerOptions o;
    o.bake = bake_options_from_args(args);
    if (o.bake.lightmap % 2) throw UsageError("--lightmap must be even for the video frame");
    o.network.port = 0;
    o.network.web_root = LIGHTCAST_WEB_DIR;
    const ScopedSceneDir scene_dir("bench-web");   // outlives the server
    o.network.scene_root = scene_dir.path;
    atlas_for_lightmap(scene, o.bake.lightmap);
    auto context = create_context_from_args(args);
    log_info("computing the lightmap (", o.bake.lightmap, "x", o.bake.lightmap, ")...");
    RenderServer server(scene, o);
    const auto v3 = [](const glm::vec3& v) { return cat(v.x, ",", v.y, ",", v.z); };
    const std::string url = page_url(server, cat("size=", width, "x", height, "&hud=0&eye=", v3(camera.position),
                                                 "&target=", v3(camera.position + camera.forward),
                                                 "&fov=", glm::degrees(camera.yfov)));
    const std::filesystem::path json_path = out / "web_fps.json";
    log_info("measuring the page for ", seconds, " s: ", url);
    const int status = run_while_serving(server, {args.require("--node"), args.require("--capture"), url, "--bench",
                                                  std::to_string(seconds), "--no-quiet", json_path.string()});
    if (status != 0) throw std::runtime_error(cat("the page benchmark failed (exit ", status, ")"));
    nlohmann::json result = nlohmann::json::parse(std::ifstream(json_path));
    result["scene"] = scene.source;
    result["lightmap"] = o.bake.lightmap;
    result["seconds"] = seconds;
    result["renderer"] = "headless chromium, ANGLE on SwiftShader (software), 2 cores";
    std::ofstream(json_path) << result.dump(1) << '\n';
    std::printf("web client %dx%d: %.1f ms per frame with lightmap sampling (%.1f FPS), %.1f ms without (%.1f FPS): "
                "ratio %.3f over %d s; wrote %s\n", width, height, result["gi_on_ms"].get<double>(),
                result["fps_on"].get<double>(), result["gi_off_ms"].get<double>(), result["fps_off"].get<double>(),
                result["ratio"].get<double>(), seconds, json_path.c_str());
    return 0;
}

}  // namespace lc
