// lightcast bench pixel: the per-pixel cone tracer (screen-vct: the Cloud
// Baking baseline's GI map and the view-dependent reference) frame by frame,
// with and without the depth pre-pass, interleaved in one run, at several
// picture sizes and voxel resolutions. A frame is what the baseline's "gimap"
// stage does: the forward pass with direct light and per-pixel cones into a
// float target, to glFinish; voxelization and injection happen once before.
#include "apps/common/cli_args.h"
#include "apps/common/experiments.h"
#include "apps/common/gi_setup.h"
#include "apps/common/scene_setup.h"
#include "apps/lightcast/commands.h"
#include "engine/direct_renderer.h"
#include "engine/gl_objects.h"
#include "engine/log.h"
#include "gi/gi_sources.h"
#include "gi/lightmap_baker.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>

namespace lc {
namespace {

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

// One frame into `fbo` (cleared), to completion: wall milliseconds.
double timed_frame(DirectRenderer& renderer, const Camera& camera, GLuint fbo, int width, int height) {
    const auto t = std::chrono::steady_clock::now();
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, width, height);
    const float zero[4] = {0, 0, 0, 1}, one = 1.0f;
    glClearNamedFramebufferfv(fbo, GL_COLOR, 0, zero);
    glClearNamedFramebufferfv(fbo, GL_DEPTH, 0, &one);
    renderer.draw(camera, float(width) / float(height));
    glFinish();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

int run_bench_pixel(int argc, char** argv) {
    ArgParser args("lightcast bench pixel [options] --out DIR",
                   "Times the per-pixel cone tracer (screen-vct, the Cloud Baking baseline's GI map) per frame,\n"
                   "with the depth pre-pass (each pixel shaded once) and without (plain forward shading, every\n"
                   "covered fragment traced), and with the pre-pass but without empty-space skipping (every\n"
                   "sample in empty cells taken: the same picture, docs/gi.md), interleaved frame by frame in\n"
                   "one run, for each --sizes x --voxels.\n"
                   "The scene is voxelized and lit once per voxel resolution; a frame is the forward pass with\n"
                   "direct light and cones into a float target, to glFinish (wall time: GL timers miss work on\n"
                   "software renderers). Writes DIR/pixel.json and prints medians and their ratio.");
    add_scene_options(args);
    add_gl_option(args);
    add_camera_options(args);
    add_gi_options(args);
    args.option("--sizes", "LIST", "picture sizes, comma-separated WxH", "640x480,1280x720")
        .option("--voxel-list", "LIST", "voxel resolutions, comma-separated (overrides --voxels)", "64,256")
        .option("--frames", "N", "frames per variant and configuration (after 1 warm-up each)", "5")
        .option("--out", "DIR", "output folder");
    if (!args.parse(argc, argv, 2)) {
        std::fputs(args.help().c_str(), stdout);
        return 0;
    }
    const std::filesystem::path out = args.require("--out");
    const int frames = parse_int("--frames", args.require("--frames"), 1, 1000);
    std::vector<std::pair<int, int>> sizes;
    for (const std::string& s : comma_items(args.require("--sizes"))) sizes.push_back(parse_size("--sizes", s));
    const std::vector<int> voxel_list = parse_int_list("--voxel-list", args.require("--voxel-list"), 8, 512);
    std::filesystem::create_directories(out);

    Scene scene = load_scene_from_args(args);
    const Camera camera = camera_from_args(args, scene);
    BakeOptions bake = bake_options_from_args(args);
    atlas_for_lightmap(scene, bake.lightmap);
    auto context = create_context_from_args(args);
    GpuScene gpu(scene);
    nlohmann::json rows = nlohmann::json::array();
    for (const int voxels : voxel_list) {
        bake.voxels = voxels;
        bake.camera_position = camera.position;
        // One renderer per variant: switching one renderer would rebuild its
        // program every frame and time the compile.
        DirectRenderer with_prepass(gpu, {1024, DepthPrepass::On}), without_prepass(gpu, {1024, DepthPrepass::Off}),
            without_skipping(gpu, {1024, DepthPrepass::On});
        LightmapBaker baker(gpu, with_prepass.lights(), bake);
        baker.bake();   // the voxels, their light and bounces: what the baseline has before its frames
        ScreenVctGi screen(baker.grid(), baker.radiance(), baker.cones(), baker.area_lights());
        ConeOptions every_sample = baker.cones();
        every_sample.skip_empty = false;
        ScreenVctGi screen_every_sample(baker.grid(), baker.radiance(), every_sample, baker.area_lights());
        with_prepass.set_gi(&screen);
        without_prepass.set_gi(&screen);
        without_skipping.set_gi(&screen_every_sample);
        for (const auto& [width, height] : sizes) {
            Framebuffer fbo = Framebuffer::create();
            Texture color = create_texture_2d(GL_RGBA16F, width, height, GL_NEAREST);
            Texture depth = create_texture_2d(GL_DEPTH_COMPONENT32F, width, height, GL_NEAREST);
            glNamedFramebufferTexture(fbo.id(), GL_COLOR_ATTACHMENT0, color.id(), 0);
            glNamedFramebufferTexture(fbo.id(), GL_DEPTH_ATTACHMENT, depth.id(), 0);
            std::vector<double> on, off, every;
            timed_frame(with_prepass, camera, fbo.id(), width, height);   // warm-up: each compiles its program
            timed_frame(without_prepass, camera, fbo.id(), width, height);
            timed_frame(without_skipping, camera, fbo.id(), width, height);
            for (int f = 0; f < frames; ++f) {
                on.push_back(timed_frame(with_prepass, camera, fbo.id(), width, height));
                off.push_back(timed_frame(without_prepass, camera, fbo.id(), width, height));
                every.push_back(timed_frame(without_skipping, camera, fbo.id(), width, height));
            }
            const double m_on = median(on), m_off = median(off), m_every = median(every);
            std::printf("per-pixel VCT %dx%d, %d^3 voxels: %.1f ms with the depth pre-pass, %.1f ms without (ratio %.3f); "
                        "%.1f ms with the pre-pass and every empty sample taken (skipping them: ratio %.3f; "
                        "%d frames each, medians)\n",
                        width, height, voxels, m_on, m_off, m_on / m_off, m_every, m_on / m_every, frames);
            std::fflush(stdout);
            rows.push_back({{"width", width}, {"height", height}, {"voxels", voxels}, {"prepass_ms", on},
                            {"no_prepass_ms", off}, {"prepass_median_ms", m_on}, {"no_prepass_median_ms", m_off},
                            {"ratio", m_on / m_off}, {"every_sample_ms", every}, {"every_sample_median_ms", m_every},
                            {"skipping_ratio", m_on / m_every}});
        }
    }
    const std::string gl = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    std::ofstream(out / "pixel.json") << nlohmann::json{{"scene", scene.source}, {"renderer", gl},
                                                         {"frames", frames}, {"rows", rows}}
                                             .dump(1)
                                      << '\n';
    std::printf("wrote %s\n", (out / "pixel.json").c_str());
    return 0;
}

}  // namespace lc
