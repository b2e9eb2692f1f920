#include "gi/gi_sources.h"

namespace lc {
namespace {

Texture upload_rgba16f(const FloatImage& image) {
    Texture t = create_texture_2d(GL_RGBA16F, image.width, image.height, GL_LINEAR);
    glTextureSubImage2D(t.id(), 0, 0, 0, image.width, image.height, GL_RGBA, GL_FLOAT, image.rgba.data());
    return t;
}

}  // namespace

LightmapGi::LightmapGi(const FloatImage& image, const FloatImage& direction) : owned_(upload_rgba16f(image)) {
    lightmap_ = owned_.id();
    if (!direction.rgba.empty()) {
        owned_direction_ = upload_rgba16f(direction);
        direction_ = owned_direction_.id();
    }
}

void LightmapGi::bind(const Program&) const {
    glBindTextureUnit(3, lightmap_);
    if (direction_) glBindTextureUnit(4, direction_);
}

}  // namespace lc
