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
#include "engine/image_io.h"
#include "engine/log.h"
#include "gi/gi_sources.h"

#include <nlohmann/json.hpp>

#include <glm/gtc/constants.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <optional>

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
                   "and captures a web client (headless chromium, the same camera and size, the lightmap\n"
                   "through the H.264 stream): the lightcast page, or with --client three the three.js\n"
                   "example (/examples/three/, docs/three.md), then writes DIR/native.png, DIR/web.png, DIR/diff.png\n"
                   "(|native - web| x 4) and DIR/compare.json with the SSIM of the two pictures' luminance\n"
                   "(per page with --second-look-at).\n"
                   "Needs Node.js, chromium and tests/web/node_modules (./scripts/deps installs them).");
    add_scene_options(args);
    add_gl_option(args);
    add_camera_options(args);
    add_gi_options(args);
    add_stream_options(args);
    args.option("--size", "WxH", "picture size in pixels", "640x480")
        .option("--exposure", "EV", "exposure in stops of both pictures", "0")
        .option("--aov", "combined|direct|indirect", "what both render: indirect isolates the streamed lightmap", "combined")
        .option("--crf", "Q", "x264 constant quality of the stream", "18")
        .option("--second-look-at", "ex,ey,ez,tx,ty,tz",
                "a second page at this camera, open at the same time as the first (needs --specular\n"
                "directional: one stream for both, each page's specular for its own eye); writes web1.png,\n"
                "native1.png, diff1.png")
        .option("--client", "page|three", "the web client: lightcast's page or the three.js example", "page")
        .option("--static", "DIR", "with --client three: no stream; the example loads a studio export (DIR/scene.gltf\n"
                "and DIR/lightmap.exr, from lightcast-studio --export) and the native client renders with\n"
                "DIR/lightmap.exr (same --scene; the lightmap size is the EXR's)")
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

    const std::string client = args.require("--client");
    if (client != "page" && client != "three") throw UsageError("--client " + client + ": expected page or three");
    if (client == "three" && aov == "indirect")
        throw UsageError("--client three renders --aov combined or direct");
    const std::string client_label = client == "three" ? "three.js" : "web";

    // A static export: its lightmap replaces the stream's, at its own size.
    const std::optional<std::filesystem::path> static_dir =
        args.get("--static") ? std::optional<std::filesystem::path>(*args.get("--static")) : std::nullopt;
    std::optional<FloatImage> static_lightmap;
    if (static_dir) {
        if (client != "three") throw UsageError("--static needs --client three");
        for (const char* file : {"scene.gltf", "lightmap.exr"})
            if (!std::filesystem::exists(*static_dir / file))
                throw UsageError(cat("--static ", static_dir->string(), ": no ", file, " (make it with lightcast-studio --export)"));
        static_lightmap = read_exr((*static_dir / "lightmap.exr").string());
        if (static_lightmap->width != static_lightmap->height)
            throw UsageError(cat("--static: ", static_dir->string(), "/lightmap.exr is ", static_lightmap->width, "x",
                                 static_lightmap->height, ", not a square lightmap"));
        if (args.has("--lightmap") && parse_int("--lightmap", args.require("--lightmap"), 1, 1 << 16) != static_lightmap->width)
            throw UsageError(cat("--static: the export's lightmap is ", static_lightmap->width,
                                 "^2; leave out --lightmap (its atlas must be the export's)"));
    }

    Scene scene = load_scene_from_args(args);
    const Camera camera = camera_from_args(args, scene);
    RenderServerOptions o;
    o.bake = bake_options_from_args(args);
    if (static_lightmap && !args.has("--lightmap")) o.bake.lightmap = static_lightmap->width;
    if (o.bake.lightmap % 2) throw UsageError("--lightmap must be even for the video frame");
    o.codec.crf = parse_float("--crf", args.require("--crf"));
    const StreamChoices stream = stream_choices_from_args(args);
    stream.apply_to(o);
    o.network.port = 0;
    o.network.web_root = LIGHTCAST_WEB_DIR;
    const ScopedSceneDir scene_dir("compare");   // outlives the server
    o.network.scene_root = scene_dir.path;
    atlas_for_lightmap(scene, o.bake.lightmap);
    auto context = create_context_from_args(args, width, height);
    log_info("computing the lightmap (", o.bake.lightmap, "x", o.bake.lightmap, ")...");
    RenderServer server(scene, o);
    if (static_dir) {
        // Served next to the scene: /scene/static/ (the server's scene folder).
        std::filesystem::copy(*static_dir, scene_dir.path / "static", std::filesystem::copy_options::recursive);
    }

    // A second page at another camera, open at the same time: with
    // --specular directional both are served by one stream and each
    // evaluates the specular part for its own eye.
    std::vector<Camera> cameras = {camera};
    if (auto second = args.get("--second-look-at")) {
        const std::vector<float> v = parse_floats("--second-look-at", *second, 6);
        cameras.push_back(look_at({v[0], v[1], v[2]}, {v[3], v[4], v[5]}, camera.yfov));
    }
    std::vector<std::string> capture = {args.require("--node"), args.require("--capture")};
    for (std::size_t i = 0; i < cameras.size(); ++i) {
        const Camera& c = cameras[i];
        const std::string url = page_url(server, cat("size=", width, "x", height, "&hud=0&exposure=", exposure,
                                    "&eye=", csv3(c.position), "&target=", csv3(c.position + c.forward),
                                    "&fov=", glm::degrees(c.yfov), "&output=", aov,
                                              static_dir ? "&static=/scene/static/" : ""),
                                          client == "three" ? "examples/three/" : "");
        log_info("capturing the page: ", url);
        capture.push_back(url);
        capture.push_back((out / (i == 0 ? "web.png" : cat("web", i, ".png"))).string());
    }
    // Keep what the pages' clients were sent last (it is gone once they close):
    // a client's own stream (per-client specular), else the one shared stream.
    FloatImage lightmap, direction;
    const bool shared = !server.options().per_client_specular;
    if (cameras.size() > 1 && !shared)
        throw UsageError("--second-look-at needs one stream for both pages: --specular directional");
    const int status = run_while_serving(server, capture, [&] {
        if (server.clients() != cameras.size()) return;
        lightmap = shared ? server.lightmap() : server.client_lightmap(server.client_ids().front());
        direction = server.direction();
    });
    if (status != 0) throw std::runtime_error(cat("the page capture failed (exit ", status, "); see the messages above"));
    if (static_lightmap) lightmap = *static_lightmap, direction = FloatImage();
    if (lightmap.rgba.empty()) throw std::runtime_error("the page never received a lightmap frame");

    GpuScene gpu(scene);
    DirectRenderer renderer(gpu);
    renderer.set_lights(server.lights());
    LightmapGi gi(lightmap, direction);
    renderer.set_gi(&gi);
    renderer.set_output(aov == "direct" ? RenderOutput::Direct : aov == "indirect" ? RenderOutput::Indirect : RenderOutput::Combined);
    nlohmann::json views = nlohmann::json::array();
    double min_ssim = 1.0;
    for (std::size_t i = 0; i < cameras.size(); ++i) {
        const Camera& c = cameras[i];
        const std::string suffix = i == 0 ? "" : std::to_string(i);
        const ByteImage native = to_display(renderer.render(c, width, height), exposure);
        const std::filesystem::path web_png = out / ("web" + suffix + ".png");
        const ByteImage web = read_png(web_png);
        if (web.width != width || web.height != height)
            throw std::runtime_error(cat("the page captured ", web.width, "x", web.height, ", expected ", width, "x", height));
        write_png(out / ("native" + suffix + ".png"), native);
        const FloatImage a = display_values(native), b = display_values(web);
        write_png(out / ("diff" + suffix + ".png"), to_bytes(abs_difference(a, b, 4.0f)));
        const double ssim = ssim_luminance(b, a);
        double mean_abs = 0.0;
        for (std::size_t k = 0; k < a.rgba.size(); ++k)
            if (k % 4 != 3) mean_abs += std::abs(a.rgba[k] - b.rgba[k]) * 255.0;
        mean_abs /= static_cast<double>(a.rgba.size()) * 0.75;
        min_ssim = std::min(min_ssim, ssim);
        views.push_back({{"camera", {{"eye", {c.position.x, c.position.y, c.position.z}},
                                     {"forward", {c.forward.x, c.forward.y, c.forward.z}},
                                     {"fov_y_deg", glm::degrees(c.yfov)}}},
                         {"ssim", ssim}, {"mean_abs_diff_8bit", mean_abs},
                         {"native", "native" + suffix + ".png"}, {"web", "web" + suffix + ".png"},
                         {"diff", "diff" + suffix + ".png (x4)"}});
        std::printf("native vs %s%s: SSIM %.4f, mean |difference| %.2f/255 (%s, %dx%d, lightmap %d, crf %.0f, specular %s)\n",
                    client_label.c_str(), suffix.empty() ? "" : cat(" (page ", i + 1, ")").c_str(), ssim, mean_abs, aov.c_str(), width, height,
                    o.bake.lightmap, o.codec.crf, to_string(o.bake.specular));
    }
    nlohmann::json report = {{"scene", scene.source}, {"size", {width, height}}, {"lightmap", o.bake.lightmap},
                             {"voxels", o.bake.voxels}, {"crf", o.codec.crf}, {"codec", server.codec_string()},
                             {"specular", to_string(o.bake.specular)},
                             {"streams_encoded", shared ? 1 : static_cast<int>(cameras.size())},
                             {"frames_encoded", server.frames_encoded()},
                             {"tone_curve", nlohmann::json::parse(server.options().curve.json())}, {"aov", aov},
                             {"client", client}, {"static", static_dir ? static_dir->string() : ""},
                             {"ssim", views[0]["ssim"]}, {"mean_abs_diff_8bit", views[0]["mean_abs_diff_8bit"]},
                             {"camera", views[0]["camera"]}, {"native", "native.png"}, {"web", "web.png"},
                             {"diff", "diff.png (x4)"}, {"ssim_min", min_ssim}, {"views", views}};
    std::ofstream(out / "compare.json") << report.dump(1) << '\n';
    std::printf("wrote %s (lowest SSIM %.4f over %zu page(s))\n", (out / "compare.json").c_str(), min_ssim, cameras.size());
    return 0;
}

}  // namespace lc
