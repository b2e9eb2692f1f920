// The native reference client: forward rendering of direct light (punctual
// lights with shadow maps, shared BRDF) plus emission, plus indirect light
// from a GiSource (the lightmap, or per-pixel cone tracing) when one is set.
#pragma once

#include "engine/camera.h"
#include "engine/depth_pass.h"
#include "engine/gpu_scene.h"
#include "engine/image_io.h"
#include "engine/light_set.h"
#include "engine/shader.h"

#include <memory>

namespace lc {

// A depth-only pass first, then shading with early depth tests, so each
// pixel is shaded once: worth it where a fragment is expensive (cones traced
// per pixel), a loss where it is cheap (a lightmap fetch).
enum class DepthPrepass { Auto, On, Off };   // Auto: on for GiSource::traces_per_pixel()

struct DirectRendererOptions {
    int shadow_resolution = 1024;
    DepthPrepass depth_prepass = DepthPrepass::Auto;
};

// What a render writes (the --aov flag).
// IndirectSpecular and IndirectDiffuse split Indirect (bench views). The
// last three (not --aov values) are the surface a pixel sees, for ground
// truth per pixel on the CPU:
// SurfacePoint (xyz = world position, w = roughness), SurfaceNormal (the
// shaded side's unit normal; 0 where no surface) and SpecularFresnel (the
// factor the specular luminance is scaled by: IndirectSpecular = it x L).
enum class RenderOutput {
    Combined, Direct, Indirect, Albedo, IndirectSpecular, IndirectDiffuse,
    SurfacePoint, SurfaceNormal, SpecularFresnel,
    LightmapIrradiance   // the GI's diffuse RGB itself (irradiance / pi), no albedo: shows a lightmap as it is
};

// Indirect light for the forward pass. The renderer calls bind() before
// drawing; the GI passes implement it (gi/), so engine/ needs no GI code.
class GiSource {
public:
    virtual ~GiSource() = default;
    virtual int mode() const = 0;                     // LC_GI_* in shaders/forward.frag
    virtual void bind(const Program& program) const = 0;
    virtual bool traces_per_pixel() const { return false; }   // fragments trace cones: pre-pass pays
};

class DirectRenderer {
public:
    DirectRenderer(const GpuScene& scene, const DirectRendererOptions& options = {});

    // Shadow maps and the light block; call when lights or geometry change.
    void set_lights(const std::vector<Light>& lights);
    const LightSet& lights() const { return lights_; }

    void set_gi(const GiSource* gi) { gi_ = gi; }   // nullptr: direct light only
    void set_output(RenderOutput output) { output_ = output; }
    void set_depth_prepass(DepthPrepass p) { depth_prepass_ = p; }
    bool uses_depth_prepass() const;

    // Draws into the bound draw framebuffer (viewport set by the caller).
    void draw(const Camera& camera, float aspect);

    // Renders offscreen into a float target and reads it back (linear HDR).
    FloatImage render(const Camera& camera, int width, int height);

private:
    const GpuScene& scene_;
    LightSet lights_;
    const GiSource* gi_ = nullptr;
    RenderOutput output_ = RenderOutput::Combined;
    DepthPrepass depth_prepass_;
    Program program_;   // built lazily: the GI variant and the pre-pass decide the defines
    int program_mode_ = -1;
    bool program_early_z_ = false;
    std::unique_ptr<DepthPass> depth_pass_;   // built on first use
};

}  // namespace lc
