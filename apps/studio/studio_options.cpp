#include "apps/studio/studio_options.h"

#include "apps/common/gi_setup.h"
#include "apps/common/scene_setup.h"
#include "engine/light_spec.h"
#include "engine/log.h"
#include "engine/scene_loader.h"

namespace lc {

void add_studio_options(ArgParser& args) {
    add_scene_options(args);
    add_gi_options(args);
    add_server_refine_options(args);
    args.option("--serve", "PORT", "also run the render server on this port (HTTP + WebSocket, as 'lightcast serve')")
        .option("--bind", "ADDR", "address to listen on with --serve", "127.0.0.1")
        .option("--token", "T", "secret that browser light edits must carry (default: edits refused)")
        .option("--web-root", "DIR", "folder served at / with --serve", LIGHTCAST_WEB_DIR)
        .option("--size", "WxH", "window size in pixels", "1600x900")
        .option("--frames", "N", "render N frames, then exit (with --screenshot, --export, --check)")
        .option("--screenshot", "OUT.png", "after the last frame, write the whole window (panels included) as PNG")
        .option("--export", "DIR",
                "bake the full lightmap and write DIR/lightmap.exr, DIR/lightmap.png and DIR/scene.gltf;\n"
                "without --frames this runs headless (EGL, no window) and exits")
        .flag("--check", "after the last frame, check that the window is not blank and every panel was drawn");
}

StudioOptions studio_options_from_args(const ArgParser& args) {
    StudioOptions o;
    o.scene = args.get_or("--scene", "builtin:cornell");
    o.lights = args.all("--light");
    o.no_default_light = args.has("--no-default-light");
    o.bake = bake_options_from_args(args);
    o.refine = server_refine_from_args(args);
    if (o.bake.lightmap % 2) throw UsageError("--lightmap must be even for the video frame");
    if (auto p = args.get("--serve")) o.serve_port = parse_int("--serve", *p, 0, 65535);
    o.bind = args.require("--bind");
    o.token = args.get_or("--token", "");
    o.web_root = args.require("--web-root");
    std::tie(o.width, o.height) = parse_size("--size", args.require("--size"));
    if (o.width < 640 || o.height < 400) throw UsageError("--size must be at least 640x400");
    if (auto f = args.get("--frames")) o.frames = parse_int("--frames", *f, 1, 1 << 24);
    o.screenshot = args.get_or("--screenshot", "");
    o.export_dir = args.get_or("--export", "");
    o.check = args.has("--check");
    if ((!o.screenshot.empty() || o.check) && o.frames == 0)
        throw UsageError("--screenshot and --check need --frames N");
    return o;
}

Scene load_studio_scene(const std::string& spec, const std::vector<std::string>& lights, bool no_default_light) {
    Scene scene = load_scene(spec);
    for (const std::string& l : lights) {
        try {
            scene.lights.push_back(parse_light_spec(l));
        } catch (const std::invalid_argument& e) {
            throw UsageError(cat("--light \"", l, "\": ", e.what()));
        }
    }
    add_default_sun_if_unlit(scene, spec, no_default_light);
    log_info(spec, ": ", scene.meshes.size(), " meshes, ", scene.triangle_count(), " triangles, ",
             scene.lights.size(), " lights, ", scene.cameras.size(), " cameras");
    return scene;
}

}  // namespace lc
