// Helpers the image panels share: fitting a texture into the panel and
// reading back the one texel under the mouse.
#pragma once

#include <epoxy/gl.h>
#include <glm/glm.hpp>

#include <optional>

namespace lc {

// Shows `texture` (width x height texels, row 0 at the top) as large as fits
// in the remaining panel space, keeping its aspect, at most `max_height`
// pixels tall (0: no limit). Returns the texel under the mouse, if any.
std::optional<glm::ivec2> show_texture(GLuint texture, int width, int height, float max_height = 0.0f);

// Reads one texel of a float texture (level 0) as RGBA.
glm::vec4 read_texel(GLuint texture, glm::ivec2 texel);
// Reads one texel of an unsigned-integer texture (R8UI).
unsigned read_texel_uint8(GLuint texture, glm::ivec2 texel);

}  // namespace lc
