// The studio's panels: each is one ImGui window with one job. The app owns
// them, places them (studio_layout.h) and gives each a PanelContext per frame.
// Panels never rebuild the session themselves: they post StudioActions, which
// the app carries out between frames (so no texture a draw list refers to is
// deleted mid-frame).
#pragma once

#include "apps/studio/orbit_camera.h"
#include "apps/studio/studio_session.h"
#include "apps/studio/timing_history.h"

#include <memory>
#include <optional>
#include <string>

namespace lc {

struct StudioActions {
    std::optional<std::string> open_scene;   // load this glTF (or builtin:NAME)
    std::optional<BakeOptions> apply_bake;   // rebuild the server with these settings
    std::optional<std::string> export_dir;   // bake and export into this folder
};

// What the app knows beyond the session, for display.
struct StudioInfo {
    std::string scene_path;
    std::string message;           // result of the last action
    bool message_is_error = false;
    double lightmap_age_s = 0.0;   // since a frame last changed lightmap texels
    std::size_t stale_texels = 0;  // diffuse still to fill (read back now and then)
    double studio_fps = 0.0;
    double view_ms = 0.0;          // the native view's render time
    std::string url;               // empty unless --serve
    std::uint64_t session_id = 0;  // changes when the session is rebuilt
};

struct PanelContext {
    StudioSession& session;
    const OrbitCamera& camera;
    const TimingHistory& timing;
    const StudioInfo& info;
    StudioActions& actions;
};

class Panel {
public:
    virtual ~Panel() = default;
    virtual const char* title() const = 0;
    virtual void draw(PanelContext& ctx) = 0;
};

std::unique_ptr<Panel> make_scene_panel();
std::unique_ptr<Panel> make_session_panel();
std::unique_ptr<Panel> make_lightmap_panel();
std::unique_ptr<Panel> make_markmap_panel();
std::unique_ptr<Panel> make_tsg_panel();
std::unique_ptr<Panel> make_voxels_panel();
std::unique_ptr<Panel> make_timing_panel();

}  // namespace lc
