#include "gi/gi_sources.h"

namespace lc {

LightmapGi::LightmapGi(const FloatImage& image) : owned_(Texture::create(GL_TEXTURE_2D)) {
    glTextureStorage2D(owned_.id(), 1, GL_RGBA16F, image.width, image.height);
    glTextureSubImage2D(owned_.id(), 0, 0, 0, image.width, image.height, GL_RGBA, GL_FLOAT, image.rgba.data());
    glTextureParameteri(owned_.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(owned_.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(owned_.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(owned_.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    lightmap_ = owned_.id();
}

void LightmapGi::bind(const Program&) const { glBindTextureUnit(3, lightmap_); }

}  // namespace lc
