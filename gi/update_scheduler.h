// Decides, frame by frame, what part of the lightmap to recompute (paper
// section 4.1). Plain C++ so that tests drive it without GL; the GL side
// (gi/lightmap_updater.*) carries out the plan.
//
//   scene load                -> Full: every valid texel, diffuse and specular
//   camera moved, lights still -> CameraOnly: specular (A) of visible texels
//   a light changed           -> LightChange: re-inject; diffuse + specular of
//                                visible texels; every other texel becomes stale
//   lights still, stale left  -> Fill: the stale texels of the next rows of the
//                                lightmap (a per-frame budget), plus specular of
//                                visible texels when the camera moved
//   fill done, bounces left   -> Fill with bounce_feedback: the complete
//                                lightmap's reflected light goes back into the
//                                voxels (one more bounce), every texel becomes
//                                stale and the fill starts over; so a light
//                                change shows its first bounce at once and
//                                settles to `bounce_rounds` more, each spread
//                                over frames like the fill
//   nothing changed           -> Idle: no GI work at all
//
// With view-independent (directional) specular nothing depends on the eye:
// no part is ever marked for specular, and a camera move alone computes only
// the visible texels that are stale (none once the fill is done).
#pragma once

#include <string>

namespace lc {

enum class Strategy { Full, CameraOnly, LightChange, Fill, Idle };
const char* to_string(Strategy s);

struct FrameEvents {
    bool scene_loaded = false;     // first frame, or geometry changed
    bool camera_moved = false;     // any of the three cameras differs from the last marked ones
    bool lights_changed = false;   // a light moved, changed colour/intensity, was added or removed
};

struct FramePlan {
    Strategy strategy = Strategy::Idle;
    bool reinject = false;          // run light injection and mips
    bool trace_all = false;         // every valid texel (Full)
    bool mark_visible = false;      // run VRLM marking for the three cameras
    bool visible_diffuse = false;   // marked texels need diffuse
    bool visible_specular = false;  // marked texels need specular
    bool stale_all = false;         // every diffuse becomes stale before this frame's work
    int fill_row_begin = 0;         // stale texels in rows [begin, end) get diffuse
    int fill_row_end = 0;
    bool bounce_feedback = false;   // first splat the whole lightmap into the voxels and re-inject

    // Whether any texel may need computing; if not, the frame does not even mark.
    bool marks_texels() const { return trace_all || mark_visible || fill_row_end > fill_row_begin; }
};

struct SchedulerOptions {
    int lightmap = 1024;            // rows of the lightmap
    int fill_rows_per_frame = 64;   // the fill budget: rows scanned for stale texels per frame
    int bounce_rounds = 0;          // bounces added after a light change by feedback (BakeOptions::bounces - 1)
    bool view_specular = true;      // false: directional specular (SpecularMode::Directional)
};

class UpdateScheduler {
public:
    explicit UpdateScheduler(SchedulerOptions options);

    FramePlan plan(const FrameEvents& events);

    // True while stale texels may remain (a light changed and the fill has not
    // swept the whole lightmap since) or bounces are still being fed back.
    bool filling() const { return fill_remaining_ > 0 || rounds_left_ > 0; }

private:
    SchedulerOptions options_;
    bool loaded_ = false;
    int fill_cursor_ = 0;      // next row the fill visits
    int fill_remaining_ = 0;   // rows the fill still has to visit
    int rounds_left_ = 0;      // feedback bounces still to run after the current fill
};

}  // namespace lc
