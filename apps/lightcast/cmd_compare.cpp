// lightcast compare: the native reference client and the web page side by
// side at the same camera and size. Serves the scene in process, lets
// headless chromium (tests/web/capture.mjs) render the page until its stream
// falls quiet, then renders the native frame with the very lightmap that
// client was sent (before H.264: so the difference includes codec loss).
#include "apps/common/cli_args.h"
#include "apps/common/experiments.h"
#include "apps/common/gi_setup.h"
#include "apps/common/page_runner.h"
#include "apps/common/render_server.h"
#include "apps/common/scene_setup.h"
#include "apps/lightcast/commands.h"
#include "engine/direct_renderer.h"
#include "engine/log.h"
#include "gi/gi_sources.h"

#include <nlohmann/json.hpp>

#include <glm/gtc/constants.hpp>
#include <glm/trigonometric.hpp>

#include <cstdio>
#include <fstream>

namespace lc {
namespace {

FloatImage display_values(const ByteImage& img) {
    FloatImage f;
    f.width = img.width;
    f.height = img.height;
    f.rgba.resize(img.rgba.size());
    for (std::size_t i = 0; i < img.rgba.size(); ++i) f.rgba[i] = img.rgba[i] / 255.0f;
    return f;
}

ByteImage to_bytes(const FloatImage& f) {
    ByteImage b{f.width, f.height, std::vector<std::uint8_t>(f.rgba.size())};
    for (std::size_t i = 0; i < f.rgba.size(); ++i)
        b.rgba[i] = static_cast<std::uint8_t>(std::lround(std::clamp(f.rgba[i], 0.0f, 1.0f) * 255.0f));
    return b;
}

std::string csv3(const glm::vec3& v) { return cat(v.x, ",", v.y, ",", v.z); }

}  // namespace

int run_compare(int argc, char** argv) {
    ArgParser args("lightcast compare [options] --out DIR",
                   "Renders the native reference client (direct light + the lightmap computed in process)\n"
                   "and captures the web page (headless chromium, the same camera and size, the lightmap\n"
                   "through the H.264 stream), then writes DIR/native.png, DIR/web.png, DIR/diff.png\n"
                   "(|native - web| x 4) and DIR/compare.json with the SSIM of the two pictures' luminance.\n"
                   "Needs Node.js, chromium and tests/web/node_modules (./scripts/deps installs them).");
    add_scene_options(args);
    add_gl_option(args);
    add_camera_options(args);
    add_gi_options(args);
    args.option("--size", "WxH", "picture size in pixels", "640x480")
        .option("--exposure", "EV", "exposure in stops of both pictures", "0")
        .option("--aov", "combined|direct|indirect", "what both render: indirect isolates the streamed lightmap", "combined")
        .option("--crf", "Q", "x264 constant quality of the stream", "18")
        .option("--node", "PATH", "the Node.js binary", "node")
        .option("--capture", "capture.mjs", "the page capture script", LIGHTCAST_SOURCE_DIR "/tests/web/capture.mjs")
        .option("--out", "DIR", "output folder");
    if (!args.parse(argc, argv)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    const std::filesystem::path out = args.require("--out");
    const auto [width, height] = parse_size("--size", args.require("--size"));
    const float exposure = parse_float("--exposure", args.require("--exposure"));
    std::filesystem::create_directories(out);
    const std::string aov = args.require("--aov");
    if (aov != "combined" && aov != "direct" && aov != "indirect")
        throw UsageError("--aov " + aov + ": expected combined, direct or indirect");

    Scene scene = load_scene_from_args(args);
    const Camera camera = camera_from_args(args, scene);
    RenderServerOptions o;
    o.bake = bake_options_from_args(args);
    if (o.bake.lightmap % 2) throw UsageError("--lightmap must be even for the video frame");
    o.codec.crf = parse_float("--crf", args.require("--crf"));
    o.network.port = 0;
    o.network.web_root = LIGHTCAST_WEB_DIR;
    const ScopedSceneDir scene_dir("compare");   // outlives the server
    o.network.scene_root = scene_dir.path;
    atlas_for_lightmap(scene, o.bake.lightmap);
    auto context = create_context_from_args(args, width, height);
    log_info("computing the lightmap (", o.bake.lightmap, "x", o.bake.lightmap, ")...");
    RenderServer server(scene, o);

    const std::string url = page_url(server, cat("size=", width, "x", height, "&hud=0&exposure=", exposure,
                                "&eye=", csv3(camera.position), "&target=", csv3(camera.position + camera.forward),
                                "&fov=", glm::degrees(camera.yfov), "&output=", aov));
    const std::filesystem::path web_png = out / "web.png";
    log_info("capturing the page: ", url);
    // Keep what the page's client was sent last (it is gone once the page closes).
    FloatImage lightmap;
    const int status = run_while_serving(server, {args.require("--node"), args.require("--capture"), url, web_png.string()}, [&] {
        if (server.clients() == 1) lightmap = server.client_lightmap(server.client_ids().front());
    });
    if (status != 0) throw std::runtime_error(cat("the page capture failed (exit ", status, "); see the messages above"));
    if (lightmap.rgba.empty()) throw std::runtime_error("the page never received a lightmap frame");

    GpuScene gpu(scene);
    DirectRenderer renderer(gpu);
    renderer.set_lights(server.lights());
    LightmapGi gi(lightmap);
    renderer.set_gi(&gi);
    renderer.set_output(aov == "direct" ? RenderOutput::Direct : aov == "indirect" ? RenderOutput::Indirect : RenderOutput::Combined);
    const ByteImage native = to_display(renderer.render(camera, width, height), exposure);
    const ByteImage web = read_png(web_png);
    if (web.width != width || web.height != height)
        throw std::runtime_error(cat("the page captured ", web.width, "x", web.height, ", expected ", width, "x", height));
    write_png(out / "native.png", native);
    const FloatImage a = display_values(native), b = display_values(web);
    write_png(out / "diff.png", to_bytes(abs_difference(a, b, 4.0f)));
    const double ssim = ssim_luminance(b, a);
    double mean_abs = 0.0;
    for (std::size_t i = 0; i < a.rgba.size(); ++i)
        if (i % 4 != 3) mean_abs += std::abs(a.rgba[i] - b.rgba[i]) * 255.0;
    mean_abs /= static_cast<double>(a.rgba.size()) * 0.75;

    const nlohmann::json report = {{"scene", scene.source}, {"size", {width, height}}, {"lightmap", o.bake.lightmap},
                                   {"voxels", o.bake.voxels}, {"crf", o.codec.crf}, {"codec", server.codec_string()},
                                   {"tone_curve", nlohmann::json::parse(server.options().curve.json())},
                                   {"camera", {{"eye", {camera.position.x, camera.position.y, camera.position.z}},
                                               {"forward", {camera.forward.x, camera.forward.y, camera.forward.z}},
                                               {"fov_y_deg", glm::degrees(camera.yfov)}}},
                                   {"aov", aov}, {"ssim", ssim}, {"mean_abs_diff_8bit", mean_abs},
                                   {"native", "native.png"}, {"web", "web.png"}, {"diff", "diff.png (x4)"}};
    std::ofstream(out / "compare.json") << report.dump(1) << '\n';
    std::printf("native vs web: SSIM %.4f, mean |difference| %.2f/255 (%s, %dx%d, lightmap %d, crf %.0f); wrote %s\n", ssim,
                mean_abs, aov.c_str(), width, height, o.bake.lightmap, o.codec.crf, (out / "compare.json").c_str());
    return 0;
}

}  // namespace lc
