#include "apps/common/scene_setup.h"

#include "engine/light_spec.h"
#include "engine/log.h"
#include "engine/scene_loader.h"

namespace lc {

void add_scene_options(ArgParser& args) {
    args.option("--scene", "PATH|builtin:NAME", "glTF 2.0 file (.gltf/.glb) or built-in scene", "builtin:cornell")
        .repeated("--light", "SPEC",
                  "add a light, e.g. \"point pos=0,1.9,0 intensity=10\"; types directional|point|spot,\n"
                  "keys pos, dir, color, intensity (lux or candela), range, cone, inner (degrees)")
        .flag("--no-default-light", "do not add the default sun when the scene has no light");
}

void add_gl_option(ArgParser& args) {
    args.option("--gl", "egl|osmesa|glfw", "OpenGL 4.5 context: headless EGL, OSMesa fallback, or a window", "egl");
}

Scene load_scene_from_args(const ArgParser& args) {
    const std::string spec = args.get_or("--scene", "builtin:cornell");
    Scene scene = load_scene(spec);
    for (const std::string& l : args.all("--light")) {
        try {
            scene.lights.push_back(parse_light_spec(l));
        } catch (const std::invalid_argument& e) {
            throw UsageError(cat("--light \"", l, "\": ", e.what()));
        }
    }
    if (scene.lights.empty() && !args.has("--no-default-light")) {
        scene.lights.push_back(default_sun());
        log_info(spec, ": no lights in the scene; added the default sun (", "--light adds others, ",
                 "--no-default-light disables it)");
    }
    log_info(spec, ": ", scene.meshes.size(), " meshes, ", scene.triangle_count(), " triangles, ",
             scene.materials.size(), " materials, ", scene.lights.size(), " lights, ", scene.cameras.size(),
             " cameras");
    return scene;
}

GlBackend gl_backend_from_args(const ArgParser& args) {
    try {
        return parse_gl_backend(args.get_or("--gl", "egl"));
    } catch (const std::invalid_argument& e) {
        throw UsageError(cat("--gl: ", e.what()));
    }
}

}  // namespace lc
