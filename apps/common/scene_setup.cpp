#include "apps/common/scene_setup.h"

#include <cstdlib>

#include "engine/light_spec.h"
#include "engine/log.h"
#include "engine/scene_loader.h"
#include "gi/area_lights.h"

namespace lc {

void add_scene_options(ArgParser& args) {
    args.option("--scene", "PATH|builtin:NAME", "glTF 2.0 file (.gltf/.glb) or built-in scene", "builtin:cornell")
        .repeated("--light", "SPEC",
                  "add a light, e.g. \"point pos=0,1.9,0 intensity=10\"; types directional|point|spot,\n"
                  "keys pos, dir, color, intensity (lux or candela), range, cone, inner (degrees)")
        .flag("--no-default-light", "do not add the default sun when the scene has no punctual light and no emission");
}

void add_gl_option(ArgParser& args) {
    args.option("--gl", "egl|osmesa|glfw", "OpenGL 4.5 context: headless EGL, OSMesa fallback, or a window", "egl");
}

bool add_default_sun_if_unlit(Scene& scene, const std::string& spec, bool no_default_light) {
    // Emissive surfaces are lights too (glTF's area lights): a sun would
    // swamp an emissive-lit room such as a Cornell box.
    const bool punctual = !scene.lights.empty();
    const bool emissive = scene_has_emission(scene);
    if (punctual || emissive) {
        log_info(spec, ": no default sun: the scene is lit by ",
                 punctual ? cat(scene.lights.size(), " punctual light", scene.lights.size() > 1 ? "s" : "") : "",
                 punctual && emissive ? " and " : "", emissive ? "emissive surfaces" : "");
        return false;
    }
    if (no_default_light) {
        log_info(spec, ": no punctual light and no emission; no default sun (--no-default-light)");
        return false;
    }
    scene.lights.push_back(default_sun());
    log_info(spec, ": no punctual light and no emission in the scene; added the default sun (",
             "--light adds others, --no-default-light disables it)");
    return true;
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
    add_default_sun_if_unlit(scene, spec, args.has("--no-default-light"));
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

namespace lc {

std::unique_ptr<GlContext> create_context_from_args(const ArgParser& args, int width, int height) {
    GlContextOptions gl;
    gl.backend = gl_backend_from_args(args);
    gl.width = width;
    gl.height = height;
    gl.visible = false;
    auto context = GlContext::create(gl);
    log_info("GL: ", context->describe());
    return context;
}

void add_camera_options(ArgParser& args) {
    args.option("--camera-index", "K", "use the scene's K-th camera (default: the first, else a framing view)")
        .option("--look-at", "ex,ey,ez,tx,ty,tz", "camera at eye e looking at target t (overrides --camera-index)")
        .option("--fov", "DEG", "vertical field of view in degrees (default: the camera's)");
}

Camera camera_from_args(const ArgParser& args, const Scene& scene) {
    CameraChoice choice;
    if (auto k = args.get("--camera-index")) choice.index = parse_int("--camera-index", *k, 0, 1 << 20);
    if (auto la = args.get("--look-at")) {
        const std::vector<float> v = parse_floats("--look-at", *la, 6);
        choice.look_at = std::make_pair(glm::vec3(v[0], v[1], v[2]), glm::vec3(v[3], v[4], v[5]));
    }
    if (auto fov = args.get("--fov")) choice.yfov_degrees = parse_float("--fov", *fov);
    try {
        return choose_camera(scene, choice);
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
}

std::filesystem::path fresh_scene_dir(const char* purpose) {
    std::string pattern = cat("/tmp/lightcast-", purpose, "-XXXXXX");
    if (!mkdtemp(pattern.data())) throw std::runtime_error(cat("cannot create a temporary folder for the ", purpose, " scene"));
    return pattern;
}

}  // namespace lc
