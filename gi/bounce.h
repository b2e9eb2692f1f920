// Multiple bounces: splats each texel's reflected indirect radiance
// (albedo x lightmap RGB) into the voxel it lies in, giving a volume of
// bounced radiance that light injection adds before the next trace.
#pragma once

#include "engine/gl_objects.h"
#include "engine/shader.h"
#include "engine/stage_timer.h"
#include "gi/cone_tracer.h"
#include "gi/texel_gbuffer.h"

namespace lc {

class BounceSplat {
public:
    explicit BounceSplat(const VoxelGrid& grid);

    // Uses the texel list of `tracer`; writes bounce_volume().
    void run(const TexelGBuffer& tsg, const ConeTracer& tracer, GLuint lightmap, StageTimer* timer = nullptr);
    GLuint bounce_volume() const { return volume_.id(); }

private:
    VoxelGrid grid_;
    Program splat_, resolve_;
    Buffer accum_, max_;
    Texture volume_;
};

}  // namespace lc
