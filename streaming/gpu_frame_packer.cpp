#include "streaming/gpu_frame_packer.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace lc {

GpuFramePacker::GpuFramePacker(int lightmap_size)
    : size_(lightmap_size), program_({{GL_COMPUTE_SHADER, "lightmap_pack.comp"}}), frame_(Texture::create(GL_TEXTURE_2D)) {
    check_lightmap_size(size_);
    glTextureStorage2D(frame_.id(), 1, GL_RGBA8, 2 * size_, size_);
    program_.set("u_size", size_);
}

void GpuFramePacker::upload_curve(const ToneCurve& curve) {
    if (uploaded_ && curve.exposure == uploaded_->exposure && curve.white == uploaded_->white) return;
    curve.validate();
    const std::array<float, 255> mid = tone_code_midpoints(curve);
    glProgramUniform1fv(program_.id(), program_.location("u_midpoints"), 255, mid.data());
    program_.set("u_exposure", curve.exposure);
    program_.set("u_log_scale", static_cast<float>(255.0 / std::log1p(double(curve.exposure) * curve.white)));
    uploaded_ = curve;
}

ByteImage GpuFramePacker::pack(GLuint rgb, GLuint alpha, GLuint direction, const ToneCurve& curve, FrameLayout layout) {
    const bool directional = layout == FrameLayout::DirectionalL1;
    if (directional && direction == 0) throw std::runtime_error("lightmap codec: the directional_l1 layout needs the direction texture");
    upload_curve(curve);
    program_.set("u_directional", directional ? 1 : 0);
    program_.use();
    glBindTextureUnit(0, rgb);
    glBindTextureUnit(1, directional ? rgb : alpha);
    glBindTextureUnit(2, directional ? direction : rgb);
    glBindImageTexture(0, frame_.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA8);
    const GLuint groups = static_cast<GLuint>((size_ + 7) / 8);
    glDispatchCompute(groups, groups, 1);
    glMemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT);

    ByteImage out;
    out.width = 2 * size_;
    out.height = size_;
    out.rgba.resize(std::size_t(out.width) * out.height * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(frame_.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, static_cast<GLsizei>(out.rgba.size()), out.rgba.data());
    return out;
}

}  // namespace lc
