// Multiple bounces: splats each texel's reflected indirect radiance
// (albedo x lightmap RGB) into the voxel it lies in, on the side of the
// voxel's surface the texel faces, giving a volume of bounced radiance per
// side (front sides in z < resolution, back sides above) that light
// injection adds before the next trace.
#pragma once

#include "engine/gl_objects.h"
#include "engine/shader.h"
#include "engine/stage_timer.h"
#include "gi/cone_tracer.h"
#include "gi/texel_gbuffer.h"
#include "gi/voxelizer.h"

namespace lc {

class BounceSplat {
public:
    explicit BounceSplat(const VoxelGrid& grid);

    // Uses the texel list of `tracer` and the side axes of `voxels`; writes bounce_volume().
    void run(const TexelGBuffer& tsg, const ConeTracer& tracer, const Voxelizer& voxels, GLuint lightmap,
             StageTimer* timer = nullptr);
    GLuint bounce_volume() const { return volume_.id(); }

private:
    VoxelGrid grid_;
    Program splat_, resolve_;
    Buffer accum_, max_;
    Texture volume_;
};

}  // namespace lc
