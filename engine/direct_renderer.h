// The native reference client's first half: forward rendering of direct
// light (punctual lights with shadow maps, shared BRDF) plus emission.
// The lightmap's indirect light is added on top by the GI issue's passes.
#pragma once

#include "engine/camera.h"
#include "engine/gpu_scene.h"
#include "engine/image_io.h"
#include "engine/shader.h"
#include "engine/shadow_maps.h"

namespace lc {

constexpr int kMaxLights = 16;

struct DirectRendererOptions {
    int shadow_resolution = 1024;
};

class DirectRenderer {
public:
    DirectRenderer(const GpuScene& scene, const DirectRendererOptions& options = {});

    // Shadow maps and the light buffer; call when lights or geometry change.
    // Lights past kMaxLights are ignored with a warning.
    void set_lights(const std::vector<Light>& lights);

    // Draws into the bound draw framebuffer (viewport set by the caller).
    void draw(const Camera& camera, float aspect);

    // Renders offscreen into a float target and reads it back (linear HDR).
    FloatImage render(const Camera& camera, int width, int height);

private:
    const GpuScene& scene_;
    Program program_;
    ShadowMaps shadows_;
    Buffer light_buffer_;
    int light_count_ = 0;
};

}  // namespace lc
