// The lightmap pipeline: TSG, voxelization, area-light shadows, light injection, anisotropic
// mips, VRLM marking, cone tracing of the marked texels, extra bounces,
// dilation. bake() computes the whole lightmap (the paper's "scene load"
// strategy); run_frame() carries out one frame's FramePlan from the
// UpdateScheduler, so a frame's cost follows what it marks.
#pragma once

#include "engine/gpu_scene.h"
#include "engine/image_io.h"
#include "engine/light_set.h"
#include "engine/stage_timer.h"
#include "gi/area_light_set.h"
#include "gi/bounce.h"
#include "gi/cone_tracer.h"
#include "gi/dilation.h"
#include "gi/direction_smoothing.h"
#include "gi/light_injection.h"
#include "gi/texel_gbuffer.h"
#include "gi/update_scheduler.h"
#include "gi/voxelizer.h"
#include "gi/vrlm_marker.h"

#include <functional>
#include <memory>
#include <vector>

namespace lc {

struct BakeOptions {
    int lightmap = 1024;          // lightmap texels per edge (the atlas resolution)
    int voxels = 128;             // voxel grid resolution per edge (power of two)
    int bounces = 1;              // 1 = the paper's single bounce; each extra one re-injects the lightmap (CLI default: 3)
    bool bounce_tail = true;      // from 3 bounces: the last one carries the series' geometric tail (gi/bounce.h)
    int dilate = 4;               // dilation steps (>= the atlas padding)
    int area_lights = 8;          // emitters lit analytically (gi/area_light_set.h); 0 = emission only through the voxels
    ConeOptions cones;
    MarkerOptions marker;
    glm::vec3 camera_position{0.0f};   // view point for the specular part (A) of bake() in View mode
    SpecularMode specular = SpecularMode::View;   // Directional: A and direction() for every eye
    int direction_smoothing = 1;  // Directional: the gradient's mean over this many texels around each, on its surface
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

// What one run_frame() did.
struct FrameStats {
    Strategy strategy = Strategy::Idle;
    std::size_t marked = 0, marked_diffuse = 0, marked_specular = 0;
    std::size_t depth_maps = 0;   // depth maps the marking drew (the others were kept from earlier frames)
    std::size_t mark_visited = 0; // surface texels the marking visited (the tiles that may need a mark)
    std::map<std::string, StageTime> stages;
};

class LightmapBaker {
public:
    LightmapBaker(const GpuScene& scene, const LightSet& lights, const BakeOptions& options);

    // Runs every pass over every valid texel; `progress` (may be empty) hears each stage.
    BakeStats bake(const std::function<void(const std::string&, float)>& progress = {});

    // One frame: `cameras` are the current pose and the predicted ones; the
    // specular part is computed for cameras[0] unless `shared_specular` is
    // false (the server then traces it per client with trace_specular()).
    // The TSG and voxels must exist (a Full plan, or bake(), makes them).
    FrameStats run_frame(const FramePlan& plan, const std::vector<CameraPose>& cameras, bool shared_specular = true);

    // The specular part (A) of the texels the last run_frame() listed, for
    // another view: into `target` (RGBA16F, lightmap-sized; only A is written
    // there, then dilated). The render server keeps one per client, so each
    // client's stream has the specular light of its own view.
    void trace_specular(GLuint target, const glm::vec3& eye, StageTimer* timer = nullptr);

    GLuint lightmap() const { return lightmap_.id(); }     // RGBA16F, linear filtering
    // Directional mode: the gradient u of the incident luminance (RGBA16F,
    // xyz = u, world space; shaders/common/indirect.glsl); 0 in View mode.
    GLuint direction() const { return direction_.id(); }
    bool directional() const { return options_.specular == SpecularMode::Directional; }
    FloatImage read_lightmap() const { return read_texture(lightmap_.id()); }   // rows in UV order (v = 0 first)
    FloatImage read_texture(GLuint lightmap_sized_rgba) const;
    const VoxelGrid& grid() const { return grid_; }
    const AreaLightSet& area_lights() const { return area_lights_; }
    RadianceVolume radiance() const { return injection_.radiance(); }
    const Voxelizer& voxelizer() const { return voxelizer_; }   // albedo/opacity volume (the studio's voxel view)
    const ConeOptions& cones() const { return options_.cones; }
    const TexelGBuffer& tsg() const { return tsg_; }
    GLuint buried() const { return tracer_.buried(); }   // R8: texels dilation replaces
    const VrlmMarker& marker() const { return marker_; }
    std::size_t count_stale() const;                       // reads back (tests, reports)

    // Light injection and mips for the LightSet's current lights (used by
    // the Cloud Baking baseline, which re-injects but traces per pixel).
    void inject(StageTimer* timer);

private:
    void prepare_geometry(StageTimer* timer);
    // `listed`: the list's length when it is not every texel (0: unknown).
    void trace_listed(const glm::vec3& camera_position, bool all_texels, bool specular, std::size_t listed,
                      StageTimer* timer);
    // One more bounce: the whole lightmap's reflected light into the voxels, then injection.
    void feed_back_bounce(StageTimer* timer);
    // The same for the texels tracer_ lists now (every valid one).
    void inject_bounce(StageTimer* timer);

    const GpuScene& scene_;
    const LightSet& lights_;
    BakeOptions options_;
    VoxelGrid grid_;
    AreaLightSet area_lights_;
    TexelGBuffer tsg_;
    Voxelizer voxelizer_;
    LightInjection injection_;
    ConeTracer tracer_;
    BounceSplat bounce_;
    Dilation dilation_;
    DirectionSmoothing direction_smoothing_;
    VrlmMarker marker_;
    Texture lightmap_, stale_, direction_;
    Texture traced_direction_;   // Directional: u as the cones give it, before smoothing
    bool geometry_ready_ = false;
    // Since the last injection of direct light: bounces splatted, the
    // reflected luminance of each splatted lightmap, the last one splatted.
    int bounce_rounds_ = 0;
    std::vector<double> reflected_sums_;
    Texture previous_bounce_input_;
};

}  // namespace lc
