// The codec's frame layout (pack_lightmap, docs/codec.md) made on the GPU
// from the lightmap textures (shaders/lightmap_pack.comp): a server frame
// then reads back one RGBA8 frame instead of float lightmaps, and the CPU
// pass over every texel goes away. The frame is byte-identical to
// pack_lightmap's of the same textures read back.
#pragma once

#include "engine/gl_objects.h"
#include "engine/image_io.h"
#include "engine/shader.h"
#include "streaming/lightmap_codec.h"

#include <optional>

namespace lc {

class GpuFramePacker {
public:
    // For N x N lightmaps (N even, 16..4096; throws std::runtime_error otherwise).
    explicit GpuFramePacker(int lightmap_size);

    // The 2N x N frame: curve(RGB of `rgb`) on the left; on the right
    // curve(A of `alpha`) as grey (RgbLeftAlphaRight), or direction_code of
    // `direction`'s xyz (DirectionalL1; `alpha` is not read). Textures are N x N
    // of any float format; `alpha` may be `rgb`.
    ByteImage pack(GLuint rgb, GLuint alpha, GLuint direction, const ToneCurve& curve, FrameLayout layout);

    int lightmap_size() const { return size_; }

private:
    void upload_curve(const ToneCurve& curve);

    int size_;
    Program program_;
    Texture frame_;   // RGBA8, 2N x N
    std::optional<ToneCurve> uploaded_;   // the curve the program's uniforms hold
};

}  // namespace lc
