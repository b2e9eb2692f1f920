// lightcast render: the native reference client's frame, written to a file.
#include "apps/common/cli_args.h"
#include "apps/common/scene_setup.h"
#include "apps/lightcast/commands.h"
#include "engine/camera.h"
#include "engine/direct_renderer.h"
#include "engine/gpu_scene.h"
#include "engine/log.h"

#include <chrono>
#include <cstdio>

namespace lc {

int run_render(int argc, char** argv) {
    ArgParser args("lightcast render [options] --out IMG.png|IMG.exr",
                   "Renders the scene with direct light (punctual lights with shadow maps, Lambert +\n"
                   "GGX BRDF) and emission. PNG is display-encoded (exposure, clamp, sRGB); EXR keeps\n"
                   "linear float radiance.");
    add_scene_options(args);
    add_gl_option(args);
    args.option("--camera-index", "K", "use the scene's K-th camera (default: the first, else a framing view)")
        .option("--look-at", "ex,ey,ez,tx,ty,tz", "camera at eye e looking at target t (overrides --camera-index)")
        .option("--fov", "DEG", "vertical field of view in degrees (default: the camera's)")
        .option("--size", "WxH", "image size in pixels", "1280x720")
        .option("--exposure", "EV", "exposure in stops applied before PNG encoding", "0")
        .option("--shadow-res", "N", "shadow map resolution in texels", "1024")
        .option("--out", "IMG", "output image (.png or .exr)");
    if (!args.parse(argc, argv)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    const std::string out = args.require("--out");
    const auto [width, height] = parse_size("--size", args.require("--size"));
    const float exposure = parse_float("--exposure", args.require("--exposure"));
    CameraChoice choice;
    if (auto k = args.get("--camera-index")) choice.index = parse_int("--camera-index", *k, 0, 1 << 20);
    if (auto la = args.get("--look-at")) {
        const std::vector<float> v = parse_floats("--look-at", *la, 6);
        choice.look_at = std::make_pair(glm::vec3(v[0], v[1], v[2]), glm::vec3(v[3], v[4], v[5]));
    }
    if (auto fov = args.get("--fov")) choice.yfov_degrees = parse_float("--fov", *fov);
    DirectRendererOptions options;
    options.shadow_resolution = parse_int("--shadow-res", args.require("--shadow-res"), 16, 8192);

    const Scene scene = load_scene_from_args(args);
    Camera camera;
    try {
        camera = choose_camera(scene, choice);
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }

    GlContextOptions gl;
    gl.backend = gl_backend_from_args(args);
    gl.width = width;
    gl.height = height;
    gl.visible = false;
    auto context = GlContext::create(gl);
    log_info("GL: ", context->describe());

    const auto start = std::chrono::steady_clock::now();
    GpuScene gpu_scene(scene);
    DirectRenderer renderer(gpu_scene, options);
    const FloatImage image = renderer.render(camera, width, height);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    write_image(out, image, exposure);
    std::printf("wrote %s (%dx%d, camera '%s', %.0f ms)\n", out.c_str(), width, height, camera.name.c_str(), ms);
    return 0;
}

}  // namespace lc
