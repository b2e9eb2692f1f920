#include "apps/studio/screenshot.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <unordered_set>

namespace lc {

ByteImage read_window(int width, int height) {
    ByteImage img;
    img.width = width;
    img.height = height;
    img.rgba.resize(static_cast<std::size_t>(width) * height * 4);
    GLint read_fbo = 0, pack = 4;
    glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &read_fbo);
    glGetIntegerv(GL_PACK_ALIGNMENT, &pack);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba.data());
    glPixelStorei(GL_PACK_ALIGNMENT, pack);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, read_fbo);
    // GL rows run bottom-up; images top-down. The window has no alpha to keep.
    const std::size_t row = static_cast<std::size_t>(width) * 4;
    for (int y = 0; y < height / 2; ++y)
        std::swap_ranges(img.rgba.begin() + y * row, img.rgba.begin() + (y + 1) * row,
                         img.rgba.begin() + (height - 1 - y) * row);
    for (std::size_t i = 3; i < img.rgba.size(); i += 4) img.rgba[i] = 255;
    return img;
}

std::size_t distinct_colours(const ByteImage& image, const ViewRect& rect) {
    ViewRect r = rect;
    if (r.width <= 0 || r.height <= 0) r = {0, 0, image.width, image.height};
    const int x1 = std::min(r.x + r.width, image.width), y1 = std::min(r.y + r.height, image.height);
    std::unordered_set<std::uint32_t> colours;
    for (int y = std::max(r.y, 0); y < y1; ++y)
        for (int x = std::max(r.x, 0); x < x1; ++x) {
            const std::uint8_t* p = &image.rgba[(static_cast<std::size_t>(y) * image.width + x) * 4];
            colours.insert(p[0] | (p[1] << 8) | (p[2] << 16));
        }
    return colours.size();
}

}  // namespace lc
