// Flags every command shares (--scene, --gl, --light, --no-default-light) and
// the scene loading they drive.
#pragma once

#include "apps/common/cli_args.h"
#include "engine/camera.h"
#include "engine/gl_context.h"
#include "engine/scene.h"

namespace lc {

void add_scene_options(ArgParser& args);
void add_gl_option(ArgParser& args);

// Loads --scene, adds --light lights, and adds the default sun when the scene
// then has no light at all (unless --no-default-light). Logs what it did.
Scene load_scene_from_args(const ArgParser& args);

GlBackend gl_backend_from_args(const ArgParser& args);

// --camera-index, --look-at, --fov.
void add_camera_options(ArgParser& args);
Camera camera_from_args(const ArgParser& args, const Scene& scene);

}  // namespace lc
