// Dilation: fills chart padding (and texels flagged as buried) from their
// valid neighbours, one texel ring per step, so bilinear sampling shows no
// seams at chart edges.
#pragma once

#include "engine/gl_objects.h"
#include "engine/shader.h"
#include "engine/stage_timer.h"
#include "gi/texel_gbuffer.h"

namespace lc {

class Dilation {
public:
    explicit Dilation(int resolution);

    // Dilates `lightmap` in place by `steps` texels.
    void run(const TexelGBuffer& tsg, GLuint buried, GLuint lightmap, int steps, StageTimer* timer = nullptr,
             const char* stage = "dilate");

private:
    int resolution_;
    Program seed_, step_;
    Texture scratch_, filled_[2];
};

}  // namespace lc
