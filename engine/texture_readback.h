// Reading a GL texture back into a FloatImage (rows in GL order: the first
// row is t = 0).
#pragma once

#include "engine/image_io.h"

#include <epoxy/gl.h>

namespace lc {

// Level 0 of `texture` (any colour format GL converts to RGBA float) of `width` x `height`.
FloatImage read_texture_rgba(GLuint texture, int width, int height);

}  // namespace lc
