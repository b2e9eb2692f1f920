// The whole lightmap at once (the paper's "scene load" strategy): TSG,
// voxelization, light injection, mips, cone tracing of every valid texel,
// optional extra bounces, dilation. The passes are separate objects so the
// update scheduler can rerun any of them over a subset of texels.
#pragma once

#include "engine/gpu_scene.h"
#include "engine/image_io.h"
#include "engine/light_set.h"
#include "engine/stage_timer.h"
#include "gi/bounce.h"
#include "gi/cone_tracer.h"
#include "gi/dilation.h"
#include "gi/light_injection.h"
#include "gi/texel_gbuffer.h"
#include "gi/voxelizer.h"

#include <functional>
#include <memory>

namespace lc {

struct BakeOptions {
    int lightmap = 1024;          // lightmap texels per edge (the atlas resolution)
    int voxels = 128;             // voxel grid resolution per edge (power of two)
    int bounces = 1;              // 1 = the paper's single bounce; each extra one re-injects the lightmap
    int dilate = 4;               // dilation steps (>= the atlas padding)
    ConeOptions cones;
    glm::vec3 camera_position{0.0f};   // view point for the specular part (A)
};

struct BakeStats {
    int lightmap = 0;
    std::size_t valid_texels = 0;
    int voxel_resolution = 0;
    std::size_t filled_voxels = 0;
    std::size_t nan_texels = 0;
    int bounces = 0;
    std::map<std::string, StageTime> stages;
};

class LightmapBaker {
public:
    LightmapBaker(const GpuScene& scene, const LightSet& lights, const BakeOptions& options);

    // Runs every pass; `progress` (may be empty) hears each stage.
    BakeStats bake(const std::function<void(const std::string&, float)>& progress = {});

    GLuint lightmap() const { return lightmap_.id(); }     // RGBA16F, linear filtering
    FloatImage read_lightmap() const;                      // rows bottom-up as in UV space (v = 0 first)
    const VoxelGrid& grid() const { return grid_; }
    RadianceVolume radiance() const { return injection_.radiance(); }
    const ConeOptions& cones() const { return options_.cones; }
    const TexelGBuffer& tsg() const { return tsg_; }

private:
    const GpuScene& scene_;
    const LightSet& lights_;
    BakeOptions options_;
    VoxelGrid grid_;
    TexelGBuffer tsg_;
    Voxelizer voxelizer_;
    LightInjection injection_;
    ConeTracer tracer_;
    BounceSplat bounce_;
    Dilation dilation_;
    Texture lightmap_;
};

}  // namespace lc
