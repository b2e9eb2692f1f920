#include "engine/texture_readback.h"

namespace lc {

FloatImage read_texture_rgba(GLuint texture, int width, int height) {
    FloatImage img;
    img.width = width;
    img.height = height;
    img.rgba.resize(static_cast<std::size_t>(width) * height * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(texture, 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(img.rgba.size() * sizeof(float)),
                      img.rgba.data());
    return img;
}

}  // namespace lc
