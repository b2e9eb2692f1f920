// Reading back the whole window (panels included) and the measures the
// headless check (--check) applies to it.
#pragma once

#include "apps/studio/studio_view.h"
#include "engine/image_io.h"

#include <cstddef>

namespace lc {

// The default framebuffer's back buffer as RGBA8, rows top to bottom.
ByteImage read_window(int width, int height);

// Distinct RGB colours inside `rect` (the whole image when rect is empty).
std::size_t distinct_colours(const ByteImage& image, const ViewRect& rect = {});

}  // namespace lc
