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
    void run(const TexelGBuffer& tsg, GLuint buried, GLuint traced, GLuint smoothed, int radius,
             StageTimer* timer = nullptr);

private:
    int resolution_;
    Program program_;
};

}  // namespace lc
