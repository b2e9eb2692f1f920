#include "gi/voxel_grid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lc {

int VoxelGrid::levels() const {
    int levels = 1;
    for (int r = resolution; r > 4 && levels < 6; r /= 2) ++levels;
    return levels;
}

VoxelGrid fit_voxel_grid(const Bounds& bounds, int resolution) {
    if (resolution < 8 || resolution > 512 || (resolution & (resolution - 1)))
        throw std::invalid_argument("voxel resolution must be a power of two in [8, 512]");
    const glm::vec3 extent = bounds.extent();
    float edge = std::max({extent.x, extent.y, extent.z});
    if (!(edge > 0.0f) || !std::isfinite(edge)) edge = 1.0f;
    VoxelGrid g;
    g.resolution = resolution;
    // Margin of one voxel each side: size = edge * r / (r - 2).
    g.size = edge * resolution / (resolution - 2.0f);
    g.origin = bounds.center() - glm::vec3(g.size * 0.5f);
    return g;
}

}  // namespace lc
