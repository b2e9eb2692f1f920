#include "apps/studio/studio_layout.h"

#include <algorithm>

namespace lc {

StudioLayout tile_layout(int w, int h) {
    const int left = std::clamp(w * 22 / 100, 260, 420);
    const int right = std::clamp(w * 25 / 100, 300, 480);
    const int bottom = std::clamp(h * 34 / 100, 230, 360);
    const int session = std::clamp(h * 25 / 100, 180, 250);
    const int middle = std::max(w - left - right, 64);
    StudioLayout l;
    l.view = {left, 0, middle, std::max(h - bottom, 64)};
    l.panels["Scene"] = {0, 0, left, h - session};
    l.panels["Session"] = {0, h - session, left, session};
    const int third = h / 3;
    l.panels["Lightmap"] = {w - right, 0, right, third};
    l.panels["Markmap"] = {w - right, third, right, third};
    l.panels["TSG"] = {w - right, 2 * third, right, h - 2 * third};
    const int voxels = middle * 2 / 5;
    l.panels["Voxels"] = {left, h - bottom, voxels, bottom};
    l.panels["Timing"] = {left + voxels, h - bottom, middle - voxels, bottom};
    return l;
}

}  // namespace lc
