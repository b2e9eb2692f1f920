// Indirect light for the forward renderer (engine/direct_renderer.h):
// sampling a lightmap through TEXCOORD_1, or tracing the same cones per
// pixel (screen-vct: the view-dependent reference and the Cloud Baking GIMap).
#pragma once

#include "engine/direct_renderer.h"
#include "engine/image_io.h"
#include "gi/area_light_set.h"
#include "gi/cone_tracer.h"

namespace lc {

class LightmapGi final : public GiSource {
public:
    explicit LightmapGi(GLuint lightmap) : lightmap_(lightmap) {}
    // Uploads a lightmap read from a file (rows in UV order, v = 0 first).
    explicit LightmapGi(const FloatImage& image);
    int mode() const override { return 1; }
    void bind(const Program& program) const override;

private:
    Texture owned_;
    GLuint lightmap_ = 0;
};

// The cones plus the analytic light of the emissive surfaces (`area_lights`,
// which must outlive this), i.e. what the lightmap holds, per pixel.
class ScreenVctGi final : public GiSource {
public:
    ScreenVctGi(const VoxelGrid& grid, const RadianceVolume& radiance, const ConeOptions& cones,
                const AreaLightSet& area_lights)
        : grid_(grid), radiance_(radiance), cones_(cones), area_lights_(area_lights) {}
    int mode() const override { return 2; }
    void bind(const Program& program) const override {
        set_cone_uniforms(program, grid_, cones_, radiance_);
        area_lights_.bind();
    }

private:
    VoxelGrid grid_;
    RadianceVolume radiance_;
    ConeOptions cones_;
    const AreaLightSet& area_lights_;
};

}  // namespace lc
