// The studio's tiled default layout (Dear ImGui 1.86 has no docking): the 3D
// view in the middle, Scene and Session on the left, Lightmap, Markmap and
// TSG on the right, Voxels and Timing below the view.
#pragma once

#include "apps/studio/studio_view.h"

#include <map>
#include <string>
#include <vector>

namespace lc {

struct StudioLayout {
    ViewRect view;
    std::map<std::string, ViewRect> panels;   // by panel title
};

// For a window of `width` x `height` pixels.
StudioLayout tile_layout(int width, int height);

}  // namespace lc
