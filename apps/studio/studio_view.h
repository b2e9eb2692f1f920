// The studio's 3D view: the native reference client (DirectRenderer, direct
// light + the shared lightmap as GI) rendered offscreen in linear HDR,
// display-encoded, then copied into a rectangle of the window.
#pragma once

#include "apps/studio/texture_views.h"
#include "engine/direct_renderer.h"

namespace lc {

struct ViewRect {
    int x = 0, y = 0, width = 0, height = 0;   // window pixels, y from the top
    bool contains(float px, float py) const { return px >= x && py >= y && px < x + width && py < y + height; }
};

class StudioView {
public:
    // Renders `camera` with `renderer` into `rect` of the default framebuffer
    // (`framebuffer_height` pixels tall). Restores the GL state it changes.
    void draw(DirectRenderer& renderer, const Camera& camera, const ViewRect& rect, int framebuffer_height,
              float exposure_ev);
    double last_ms() const { return last_ms_; }

private:
    void ensure_targets(int width, int height);

    Framebuffer hdr_fbo_, display_fbo_;
    Texture color_, depth_;
    int width_ = 0, height_ = 0;
    DisplayPass display_;
    double last_ms_ = 0.0;
};

}  // namespace lc
