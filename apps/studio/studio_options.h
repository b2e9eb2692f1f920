// lightcast-studio's command line: declared once with ArgParser, so --help
// is generated from the same list.
#pragma once

#include "apps/common/cli_args.h"
#include "apps/common/gi_setup.h"
#include "engine/scene.h"
#include "gi/lightmap_baker.h"

#include <optional>
#include <string>
#include <vector>

namespace lc {

struct StudioOptions {
    std::string scene = "builtin:cornell";
    std::vector<std::string> lights;     // --light specs, for the first scene
    bool no_default_light = false;
    BakeOptions bake;
    ServerRefine refine;                 // --refine, --refine-ms, --refine-target-se ...
    std::optional<int> serve_port;       // --serve PORT: listen (HTTP + WebSocket)
    std::string bind = "127.0.0.1";
    std::string token;
    std::string web_root;
    int width = 1600, height = 900;      // window size
    int frames = 0;                      // > 0: render this many frames, then exit
    std::string screenshot;              // PNG of the whole window after the last frame
    std::string export_dir;              // bake + export (headless without --frames)
    bool check = false;                  // verify the screenshot and the panels; exit 1 if not
};

void add_studio_options(ArgParser& args);
StudioOptions studio_options_from_args(const ArgParser& args);

// Loads a scene by path or builtin:NAME, adds `lights` (--light specs) and,
// when it then has no punctual light and no emissive surface, the default
// sun (unless `no_default_light`; add_default_sun_if_unlit()).
// Throws SceneError / UsageError with a message naming the file or flag.
Scene load_studio_scene(const std::string& spec, const std::vector<std::string>& lights, bool no_default_light);

}  // namespace lc
