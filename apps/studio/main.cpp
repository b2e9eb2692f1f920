// lightcast-studio: the desktop authoring tool (GLFW + Dear ImGui). Parses
// the command line, loads the scene before any window opens (so a bad scene
// is one plain error), then runs the window, or a headless export.
#include "apps/common/cli_args.h"
#include "apps/studio/studio_app.h"
#include "apps/studio/studio_export.h"
#include "apps/studio/studio_options.h"
#include "engine/camera.h"
#include "engine/log.h"

#include <cstdio>
#include <exception>

namespace {

constexpr const char* kSummary =
    "The lightcast desktop tool: opens a window with the native reference client (direct light +\n"
    "the lightmap as GI) and panels for the Markmap, the texture-space G-buffer, the lightmap, the\n"
    "voxel volume, per-stage timings, the session, lights and GI settings. The render server runs\n"
    "in process (with --serve it also streams to browsers). Drop a .gltf/.glb on the window to\n"
    "open it. See docs/studio.md.";

// --export without --frames: no window, an EGL context, one bake.
int export_headless(const lc::StudioOptions& options, lc::Scene scene) {
    lc::GlContextOptions gl;
    gl.backend = lc::GlBackend::Egl;
    auto context = lc::GlContext::create(gl);
    lc::log_info("GL: ", context->describe());
    lc::AtlasStats atlas;
    lc::Scene atlased = lc::atlas_for_studio(scene, options.bake.lightmap, &atlas);
    lc::SessionSettings settings;
    settings.bake = options.bake;
    lc::StudioSession session(std::move(atlased), atlas, settings);
    const lc::Camera camera = lc::choose_camera(session.scene(), {});
    const lc::ExportResult r = lc::bake_and_export(session, camera.position, options.export_dir);
    std::printf("studio: %s\n", r.summary().c_str());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        lc::ArgParser args("lightcast-studio [options]", kSummary);
        lc::add_studio_options(args);
        if (!args.parse(argc, argv)) {
            std::fputs(args.help().c_str(), stdout);
            return 0;
        }
        const lc::StudioOptions options = lc::studio_options_from_args(args);
        lc::Scene scene = lc::load_studio_scene(options.scene, options.lights, options.no_default_light);
        if (!options.export_dir.empty() && options.frames == 0) return export_headless(options, std::move(scene));
        lc::StudioApp app(options, std::move(scene));
        return app.run();
    } catch (const lc::UsageError& e) {
        lc::log_error("lightcast-studio: ", e.what());
        return 2;
    } catch (const std::exception& e) {
        lc::log_error("lightcast-studio: ", e.what());
        return 1;
    }
}
