// The cubic voxel volume fitted to the scene: its world placement and size.
#pragma once

#include "engine/scene.h"

namespace lc {

struct VoxelGrid {
    glm::vec3 origin{0.0f};   // world position of the min corner
    float size = 1.0f;        // world edge length (cubic)
    int resolution = 128;     // voxels per edge

    float voxel_size() const { return size / resolution; }
    // Mip levels used for cone tracing: down to 4^3, at most 6 (128^3 .. 4^3).
    int levels() const;
};

// A cube around the scene bounds with one voxel of margin on every side, so
// surfaces on the bounds are voxelized and cones start inside the volume.
VoxelGrid fit_voxel_grid(const Bounds& bounds, int resolution);

}  // namespace lc
