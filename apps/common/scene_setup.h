// Flags every command shares (--scene, --gl, --light, --no-default-light) and
// the scene loading they drive.
#pragma once

#include "apps/common/cli_args.h"
#include "engine/camera.h"
#include "engine/gl_context.h"
#include "engine/scene.h"

#include <memory>

namespace lc {

void add_scene_options(ArgParser& args);
void add_gl_option(ArgParser& args);

// Loads --scene, adds --light lights, and adds the default sun when the scene
// then has no light at all (unless --no-default-light). Logs what it did.
Scene load_scene_from_args(const ArgParser& args);

GlBackend gl_backend_from_args(const ArgParser& args);
// An offscreen-capable context for --gl (a hidden window for glfw); logs what it got.
std::unique_ptr<GlContext> create_context_from_args(const ArgParser& args, int width = 1280, int height = 720);

// --camera-index, --look-at, --fov.
void add_camera_options(ArgParser& args);
Camera camera_from_args(const ArgParser& args, const Scene& scene);

}  // namespace lc
