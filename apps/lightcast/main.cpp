// lightcast: the command-line entry point. Dispatches to a subcommand and
// turns errors into one plain message and a non-zero exit code.
#include "apps/common/cli_args.h"
#include "apps/lightcast/commands.h"
#include "engine/log.h"
#include "engine/scene_loader.h"

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

namespace {

constexpr const char* kHelp =
    "usage: lightcast COMMAND [options]\n"
    "\n"
    "Lightmap-based global illumination for Web3D: computes indirect light in texture\n"
    "space and streams it to web clients.\n"
    "\n"
    "commands:\n"
    "  serve    the render server: HTTP + WebSocket, H.264 lightmap stream (the main job)\n"
    "  render   render a scene (direct light + optional GI) to PNG or EXR (native reference client)\n"
    "  atlas    build the lightmap atlas (TEXCOORD_1) and write the scene as glTF\n"
    "  bake     compute the whole lightmap (voxel cone tracing in texture space) to EXR\n"
    "  compare  the native frame and the web page's frame side by side (SSIM, difference image)\n"
    "  session  run a scripted session frame by frame (VRLM or the Cloud Baking baseline)\n"
    "  bench    benchmarks: 'bench vrlm' (VRLM vs Cloud Baking, paper figures 10 and 11),\n"
    "           'bench stream' (lightmap stream vs pixel streaming, server time with many clients),\n"
    "           'bench pixel' (the per-pixel cone tracer with and without its depth pre-pass); 'bench --help'\n"
    "\n"
    "Run 'lightcast COMMAND --help' for the options of a command.\n"
    "Environment: LIGHTCAST_LOG=error|warn|info|debug, LIGHTCAST_SHADER_DIR=<shaders folder>,\n"
    "LIGHTCAST_EGL_DEVICE=N (EGL device N only).\n";

struct Command {
    const char* name;
    int (*run)(int, char**);
};

constexpr Command kCommands[] = {{"serve", lc::run_serve}, {"render", lc::run_render}, {"atlas", lc::run_atlas}, {"bake", lc::run_bake},
                               {"session", lc::run_session_command}, {"bench", lc::run_bench},
                               {"compare", lc::run_compare}};

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
        std::fputs(kHelp, stdout);
        return argc < 2 ? 2 : 0;
    }
    for (const Command& c : kCommands) {
        if (std::strcmp(argv[1], c.name) != 0) continue;
        try {
            return c.run(argc - 1, argv + 1);
        } catch (const lc::UsageError& e) {
            lc::log_error("lightcast ", c.name, ": ", e.what());
            return 2;
        } catch (const std::exception& e) {
            lc::log_error("lightcast ", c.name, ": ", e.what());
            return 1;
        }
    }
    lc::log_error("lightcast: unknown command '", argv[1], "' (see lightcast --help)");
    return 2;
}
