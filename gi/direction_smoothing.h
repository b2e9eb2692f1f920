// Directional specular's gradient, smoothed over each surface before it is
// dilated and streamed (shaders/direction_smooth.comp says why).
#pragma once

#include "engine/gl_objects.h"
#include "engine/shader.h"
#include "engine/stage_timer.h"
#include "gi/texel_gbuffer.h"

namespace lc {

class DirectionSmoothing {
public:
    explicit DirectionSmoothing(int resolution);

    // `smoothed` = the mean of `traced` over the texels within `radius` on
    // the same surface (valid and not buried; radius 0 copies). Both are
    // RGBA16F images of the lightmap's size; `traced` is left as it is.
    // Every texel, or, with a texel list (gi/cone_tracer.h) of `listed`
    // entries whose neighbourhoods hold less work than the whole lightmap,
    // only the texels within `radius` of its diffuse entries: `traced`
    // changed there alone since the last run, so `smoothed` ends the same.
    void run(const TexelGBuffer& tsg, GLuint buried, GLuint traced, GLuint smoothed, int radius,
             StageTimer* timer = nullptr, GLuint texel_list = 0, std::size_t listed = 0);

private:
    int resolution_;
    Program program_;
};

}  // namespace lc
