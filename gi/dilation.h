// Dilation: fills chart padding (and texels flagged as buried) from their
// valid neighbours, one texel ring per step, so bilinear sampling shows no
// seams at chart edges. A filled texel is the mean of its 8 neighbours that
// an earlier step filled (or that have a value).
//
// The fill order depends only on the charts and the mask, so it is built
// once (a level per texel and a list of the padding texels, level by level)
// and rebuilt only when a run's seed differs from the last run's. A run then
// touches the padding texels once each, in place, instead of sweeping the
// whole lightmap once per step.
#pragma once

#include "engine/gl_objects.h"
#include "engine/shader.h"
#include "engine/stage_timer.h"
#include "gi/texel_gbuffer.h"

#include <vector>

namespace lc {

class Dilation {
public:
    explicit Dilation(int resolution);

    // Dilates `lightmap` (RGBA16F) in place by `steps` texels (an odd count
    // fills one ring more: the steps run in pairs). `buried` (R8): texels
    // with surface but no value of their own.
    void run(const TexelGBuffer& tsg, GLuint buried, GLuint lightmap, int steps, StageTimer* timer = nullptr,
             const char* stage = "dilate");

    // Texels the last run filled or cleared, and how often the fill order was built.
    std::size_t padding_texels() const { return list_size_; }
    int rebuilds() const { return rebuilds_; }

private:
    void rebuild(int levels);

    int resolution_;
    Program seed_, levels_, apply_;
    Texture filled_, level_;
    Buffer counts_, list_;
    std::vector<GLuint> level_end_;   // list end of level k at [k - 1]; the zero list after the last
    int built_levels_ = -1;
    std::size_t list_size_ = 0;
    int rebuilds_ = 0;
};

}  // namespace lc
