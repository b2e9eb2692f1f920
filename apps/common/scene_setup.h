// Flags every command shares (--scene, --gl, --light, --no-default-light) and
// the scene loading they drive.
#pragma once

#include <filesystem>

#include "apps/common/cli_args.h"
#include "engine/camera.h"
#include "engine/gl_context.h"
#include "engine/scene.h"

#include <memory>

namespace lc {

void add_scene_options(ArgParser& args);
void add_gl_option(ArgParser& args);

// Loads --scene, adds --light lights, and adds the default sun when the scene
// then has no light at all, punctual or emissive (unless --no-default-light).
// Logs what it did.
Scene load_scene_from_args(const ArgParser& args);

// The default sun rule: adds default_sun() only when `scene` has no punctual
// light and no emissive surface (emission > 0 on some triangle) and
// `no_default_light` is false; logs why it did or did not. True when added.
bool add_default_sun_if_unlit(Scene& scene, const std::string& spec, bool no_default_light);

GlBackend gl_backend_from_args(const ArgParser& args);
// An offscreen-capable context for --gl (a hidden window for glfw); logs what it got.
std::unique_ptr<GlContext> create_context_from_args(const ArgParser& args, int width = 1280, int height = 720);

// --camera-index, --look-at, --fov.
// A new empty folder under /tmp for the atlased scene a server writes and
// serves (never inside the repository or an output folder: the shared
// scenes must not be copied around). Throws when it cannot be made.
std::filesystem::path fresh_scene_dir(const char* purpose);
// The same, removed with everything in it when the object goes.
struct ScopedSceneDir {
    std::filesystem::path path;
    explicit ScopedSceneDir(const char* purpose) : path(fresh_scene_dir(purpose)) {}
    ~ScopedSceneDir() {
        std::error_code ignored;
        std::filesystem::remove_all(path, ignored);
    }
    ScopedSceneDir(const ScopedSceneDir&) = delete;
    ScopedSceneDir& operator=(const ScopedSceneDir&) = delete;
};

void add_camera_options(ArgParser& args);
Camera camera_from_args(const ArgParser& args, const Scene& scene);

}  // namespace lc
