// Multiple bounces: splats each texel's reflected indirect radiance
// (albedo x lightmap RGB) into the voxel it lies in, on the side of the
// voxel's surface the texel faces, giving a volume of bounced radiance per
// side (front sides in z < resolution, back sides above) that light
// injection adds before the next trace.
//
// A closed room's bounces form a geometric series: each adds about r times
// the one before (r: albedo times the share of reflected light that lands on
// surfaces again). The last bounce can carry the series' tail: it splats
// L + (L - L_previous) * r / (1 - r), the lightmap extrapolated to infinitely
// many bounces, so the next trace gathers about the limit (LightmapBaker
// measures r from the sums of successive lightmaps).
#pragma once

#include "engine/gl_objects.h"
#include "engine/shader.h"
#include "engine/stage_timer.h"
#include "gi/cone_tracer.h"
#include "gi/texel_gbuffer.h"
#include "gi/voxelizer.h"

#include <algorithm>

namespace lc {

// The tail scale r / (1 - r) of a geometric series whose last two
// increments are `last` and `before` (r = last / before, at most 0.95: a
// ratio near 1 would multiply noise); 0 when they do not shrink.
inline float geometric_tail_scale(double last, double before) {
    if (!(before > 0.0) || !(last > 0.0) || !(last < before)) return 0.0f;
    const double r = std::min(last / before, 0.95);
    return static_cast<float>(r / (1.0 - r));
}

class BounceSplat {
public:
    explicit BounceSplat(const VoxelGrid& grid);

    // Uses the texel list of `tracer` and the side axes of `voxels`; writes
    // bounce_volume(). tail_scale > 0: splat lightmap + (lightmap -
    // previous_lightmap) * tail_scale instead.
    void run(const TexelGBuffer& tsg, const ConeTracer& tracer, const Voxelizer& voxels, GLuint lightmap,
             StageTimer* timer = nullptr, GLuint previous_lightmap = 0, float tail_scale = 0.0f);
    // The luminance the listed texels would reflect (sum of albedo x lightmap
    // RGB over the texels run() splats).
    double reflected_luminance(const TexelGBuffer& tsg, const ConeTracer& tracer, GLuint lightmap,
                               StageTimer* timer = nullptr);
    GLuint bounce_volume() const { return volume_.id(); }

private:
    // Binds the inputs of bounce_splat.comp and finds the largest value;
    // returns the splat's fixed-point scale.
    float prepare(const TexelGBuffer& tsg, const ConeTracer& tracer, GLuint side_axes, GLuint lightmap,
                  GLuint previous_lightmap, float tail_scale);

    VoxelGrid grid_;
    Program splat_, resolve_;
    Buffer accum_, reduction_;   // reduction_: the largest value's bits, the luminance sum
    Texture volume_;
};

}  // namespace lc
