#include "gi/update_scheduler.h"

#include <algorithm>
#include <stdexcept>

namespace lc {

const char* to_string(Strategy s) {
    switch (s) {
        case Strategy::Full: return "full";
        case Strategy::CameraOnly: return "camera";
        case Strategy::LightChange: return "light";
        case Strategy::Fill: return "fill";
        case Strategy::Idle: return "idle";
    }
    return "?";
}

UpdateScheduler::UpdateScheduler(SchedulerOptions options) : options_(options) {
    if (options.lightmap < 1 || options.fill_rows_per_frame < 1)
        throw std::invalid_argument("scheduler: lightmap and fill budget must be positive");
    if (options.bounce_rounds < 0) throw std::invalid_argument("scheduler: bounce rounds must be >= 0");
}

FramePlan UpdateScheduler::plan(const FrameEvents& e) {
    FramePlan p;
    if (e.scene_loaded || !loaded_) {
        loaded_ = true;
        fill_remaining_ = 0;
        rounds_left_ = 0;   // a Full frame computes every bounce at once
        p.strategy = Strategy::Full;
        p.reinject = true;
        p.trace_all = true;
        return p;
    }
    if (e.lights_changed) {
        // The whole diffuse is out of date; what is in view is redone now,
        // the rest is filled in over the next frames, starting over.
        p.strategy = Strategy::LightChange;
        p.reinject = true;
        p.mark_visible = true;
        p.visible_diffuse = true;
        p.visible_specular = options_.view_specular;
        p.stale_all = true;
        fill_cursor_ = 0;
        fill_remaining_ = options_.lightmap;
        rounds_left_ = options_.bounce_rounds;
        return p;
    }
    if (fill_remaining_ == 0 && rounds_left_ > 0) {
        // The lightmap is complete for this many bounces: feed it back.
        --rounds_left_;
        p.bounce_feedback = true;
        p.stale_all = true;
        fill_cursor_ = 0;
        fill_remaining_ = options_.lightmap;
    }
    if (fill_remaining_ > 0) {
        p.strategy = Strategy::Fill;
        const int rows = std::min(options_.fill_rows_per_frame, fill_remaining_);
        p.fill_row_begin = fill_cursor_;
        p.fill_row_end = fill_cursor_ + rows;
        fill_cursor_ += rows;
        fill_remaining_ -= rows;
        // Visible stale texels get their diffuse too when the view changes.
        p.mark_visible = e.camera_moved;
        p.visible_diffuse = e.camera_moved;
        p.visible_specular = e.camera_moved && options_.view_specular;
        return p;
    }
    if (e.camera_moved) {
        // The fill is done, so no texel is stale: view specular retraces
        // what is in view; directional specular has nothing to compute, so
        // it does not even mark.
        p.strategy = Strategy::CameraOnly;
        p.mark_visible = options_.view_specular;
        p.visible_specular = options_.view_specular;
        return p;
    }
    p.strategy = Strategy::Idle;
    return p;
}

}  // namespace lc
