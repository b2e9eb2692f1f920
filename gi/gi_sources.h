// Indirect light for the forward renderer (engine/direct_renderer.h):
// sampling a lightmap through TEXCOORD_1, or tracing the same cones per
// pixel (screen-vct: the view-dependent reference and the Cloud Baking GIMap).
#pragma once

#include "engine/direct_renderer.h"
#include "engine/image_io.h"
#include "gi/area_light_set.h"
#include "gi/cone_tracer.h"

namespace lc {

// A directional lightmap (BakeOptions::specular = Directional) comes with its
// gradient texture (xyz = u): the renderer then evaluates the specular part
// for its own eye (shaders/common/indirect.glsl).
class LightmapGi final : public GiSource {
public:
    explicit LightmapGi(GLuint lightmap, GLuint direction = 0) : lightmap_(lightmap), direction_(direction) {}
    // Uploads a lightmap read from a file (rows in UV order, v = 0 first),
    // with its gradient when `direction` is not empty.
    explicit LightmapGi(const FloatImage& image, const FloatImage& direction = {});
    int mode() const override { return direction_ ? 3 : 1; }
    void bind(const Program& program) const override;

private:
    Texture owned_, owned_direction_;
    GLuint lightmap_ = 0, direction_ = 0;
};

// The cones plus the analytic light of the emissive surfaces (`area_lights`,
// which must outlive this), i.e. what the lightmap holds, per pixel.
class ScreenVctGi final : public GiSource {
public:
    ScreenVctGi(const VoxelGrid& grid, const RadianceVolume& radiance, const ConeOptions& cones,
                const AreaLightSet& area_lights)
        : grid_(grid), radiance_(radiance), cones_(cones), area_lights_(area_lights) {}
    int mode() const override { return 2; }
    bool traces_per_pixel() const override { return true; }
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

// The lightmap's diffuse part with the specular cone traced per pixel: the
// per-pixel specular reference against which a lightmap's specular part is
// measured with the diffuse part held equal (bench views).
class LightmapPixelSpecularGi final : public GiSource {
public:
    LightmapPixelSpecularGi(GLuint lightmap, const VoxelGrid& grid, const RadianceVolume& radiance, const ConeOptions& cones)
        : lightmap_(lightmap), grid_(grid), radiance_(radiance), cones_(cones) {}
    int mode() const override { return 4; }
    bool traces_per_pixel() const override { return true; }
    void bind(const Program& program) const override {
        set_cone_uniforms(program, grid_, cones_, radiance_);
        glBindTextureUnit(3, lightmap_);
    }

private:
    GLuint lightmap_;
    VoxelGrid grid_;
    RadianceVolume radiance_;
    ConeOptions cones_;
};

}  // namespace lc
