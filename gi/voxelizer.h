// Voxelization: the scene's surfaces into a cubic grid fitted to the scene.
// Per voxel: albedo and opacity (a voxel that contains surface is opaque),
// the mean normal, and emission, averaged with integer atomics so the same
// input gives bit-identical volumes.
#pragma once

#include "engine/gl_objects.h"
#include "engine/gpu_scene.h"
#include "engine/shader.h"
#include "engine/stage_timer.h"
#include "gi/voxel_grid.h"

#include <cstdint>
#include <vector>

namespace lc {

class Voxelizer {
public:
    explicit Voxelizer(const VoxelGrid& grid);

    // `analytic_emitters` (per material, may be empty): 1 where the emission
    // is lit analytically (gi/area_light_set.h) and so left out here, albedo
    // kept, or the cones would see it a second time.
    void run(const GpuScene& scene, StageTimer* timer = nullptr,
             const std::vector<std::uint8_t>& analytic_emitters = {});

    const VoxelGrid& grid() const { return grid_; }
    GLuint albedo_opacity() const { return albedo_opacity_.id(); }   // RGBA8
    GLuint normal() const { return normal_.id(); }                   // RGBA16F xyz, w = |mean normal|
    GLuint emission() const { return emission_.id(); }               // RGBA16F
    // R16F, level j = the grid's level j + 1: 1 where a cell holds a voxel
    // with opacity, else 0; cone tracing skips samples that read only 0.
    GLuint occupancy() const { return occupancy_.id(); }
    std::size_t count_filled() const;                                // voxels with opacity > 0 (reads back)

private:
    void build_occupancy();

    VoxelGrid grid_;
    Program raster_, resolve_, occupancy_program_;
    Framebuffer fbo_;
    Buffer accum_;
    Texture albedo_opacity_, normal_, emission_;
    Texture occupancy_;
};

}  // namespace lc
