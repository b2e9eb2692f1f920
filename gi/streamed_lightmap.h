// What the clients are sent while a light change settles. A light change
// traces the texels in view at once and the rest over the fill's frames, and
// every further bounce (fed back after each fill) changes every texel again:
// streamed as computed, a texel no viewer sees would be sent once per bounce
// and in many small frames, which on the shared scenes cost more than the
// texels in view (docs/server.md, "Sending what is out of view once"). While
// holding, the texels in view (VrlmMarker::in_view) follow the computed
// lightmap frame by frame and the others keep what the clients already have;
// the server releases the hold when the fill and its bounces are done, and
// the clients then get the whole settled lightmap in one frame.
#pragma once

#include "engine/gl_objects.h"
#include "engine/shader.h"
#include "engine/stage_timer.h"
#include "gi/dilation.h"
#include "gi/texel_gbuffer.h"

namespace lc {

class StreamedLightmap {
public:
    // `directional`: a gradient texture (directional specular) is held too.
    StreamedLightmap(int resolution, bool directional);

    // Starts holding what `lightmap` and `direction` (0 when not directional)
    // hold now: call before the frame that changes them. Holding already, it
    // keeps what it holds (the clients still have that).
    void hold(GLuint lightmap, GLuint direction);

    // While holding: the texels with in_view != 0 (R8UI) take `lightmap`'s
    // and `direction`'s values; chart padding and buried texels are then
    // dilated again from the held texels, as the baker dilates its own.
    // Returns how many texels changed: with none, the clients' picture is the
    // same, and a frame sent anyway is not free (x264 spends it refining the
    // last frame's quantization error).
    std::size_t follow_in_view(const TexelGBuffer& tsg, GLuint buried, GLuint in_view, GLuint lightmap, GLuint direction,
                        int dilate_steps, StageTimer* timer = nullptr);

    void release() { holding_ = false; }
    bool holding() const { return holding_; }
    GLuint lightmap() const { return lightmap_.id(); }     // RGBA16F, what is held
    GLuint direction() const { return direction_.id(); }   // 0 unless directional

private:
    int resolution_;
    bool holding_ = false;
    Program program_;
    Texture lightmap_, direction_;
    Buffer changed_;   // one counter
    Dilation dilation_;
};

}  // namespace lc
