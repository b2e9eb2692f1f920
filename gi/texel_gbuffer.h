// Texture-space G-buffer (TSG): every triangle rasterized conservatively into
// lightmap space, one texel per surface patch, with the surface data there.
// Recomputed only when geometry changes.
#pragma once

#include "engine/gl_objects.h"
#include "engine/gpu_scene.h"
#include "engine/shader.h"
#include "engine/stage_timer.h"

#include <cstdint>
#include <vector>

namespace lc {

// Texture units the TSG is bound to for the passes that read it.
constexpr GLuint kTsgPositionUnit = 5, kTsgNormalUnit = 6, kTsgAlbedoUnit = 7, kTsgMaterialUnit = 8,
                 kTsgEmissionUnit = 9;

class TexelGBuffer {
public:
    explicit TexelGBuffer(int resolution);

    // Rasterizes the scene (which must have uv1) into the TSG textures.
    void run(const GpuScene& scene, StageTimer* timer = nullptr);

    int resolution() const { return resolution_; }
    // Counts the runs: passes that keep data derived from the TSG (texel
    // lists) rebuild it when this changes.
    std::uint64_t generation() const { return generation_; }
    // position: RGBA32F xyz world, w validity (1 inside, 0.5 edge texel, 0 empty)
    GLuint position() const { return position_.id(); }
    GLuint normal() const { return normal_.id(); }       // RGBA16F xyz unit normal
    GLuint albedo() const { return albedo_.id(); }       // RGBA8 linear base colour
    GLuint material() const { return material_.id(); }   // RGBA8 r roughness, g metallic
    GLuint emission() const { return emission_.id(); }   // RGBA16F emitted radiance
    void bind() const;                                   // to the kTsg*Unit units

    // Reads back position (RGBA float per texel, rows in texel order).
    std::vector<float> read_position() const;
    // Texels with w > 0.
    std::size_t count_valid() const;

private:
    int resolution_;
    std::uint64_t generation_ = 0;
    Program program_;
    Framebuffer fbo_;
    Texture position_, normal_, albedo_, material_, emission_, depth_;
};

}  // namespace lc
