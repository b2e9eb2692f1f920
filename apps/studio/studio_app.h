// lightcast-studio's window: a GLFW window with Dear ImGui, one StudioSession
// (the render server in process and the native reference client), the 3D
// view in the middle and the panels tiled around it. Each frame: camera input
// (when ImGui does not want it), the local camera to the server, one server
// step, the panels, the 3D view, ImGui.
#pragma once

#include "apps/common/scene_setup.h"
#include "apps/studio/orbit_camera.h"
#include "apps/studio/panels/panel.h"
#include "apps/studio/studio_layout.h"
#include "apps/studio/studio_options.h"
#include "apps/studio/studio_session.h"
#include "apps/studio/studio_view.h"
#include "apps/studio/timing_history.h"
#include "engine/gl_context.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace lc {

class StudioApp {
public:
    // Opens the window and computes the first lightmap of `scene` (loaded,
    // not yet atlased). Throws std::runtime_error when GL or GLFW fail.
    StudioApp(StudioOptions options, Scene scene);
    ~StudioApp();
    StudioApp(const StudioApp&) = delete;
    StudioApp& operator=(const StudioApp&) = delete;

    // Runs until the window closes (or --frames N); returns the exit status.
    int run();

private:
    SessionSettings settings_for(const BakeOptions& bake) const;
    // Replaces the session; on failure keeps (or restores) the current one
    // and reports the error in the Scene panel. By value: callers pass the
    // current session's settings, and the current session is destroyed here.
    void rebuild(Scene source, BakeOptions bake, std::string path);
    void carry_out_actions();
    void handle_input(const ViewRect& view, float dt);
    void update_server(float aspect);
    void draw_overlay(const ViewRect& view, int cond);
    void draw_panels(const StudioLayout& layout, bool relayout);
    std::vector<std::string> drawn_windows() const;
    int finish_frames(const ViewRect& view_pixels);
    void report(std::string message, bool error);
    static void on_drop(GLFWwindow* window, int count, const char** paths);

    StudioOptions options_;
    std::unique_ptr<GlContext> context_;   // first: destroyed after every GL object below
    std::optional<ScopedSceneDir> scene_root_;   // --serve: the atlased scene it serves, removed on exit
    Scene source_;                         // the current scene as loaded (not atlased)
    std::unique_ptr<StudioSession> session_;
    OrbitCamera camera_;
    unsigned sent_camera_ = ~0u;
    float sent_aspect_ = 0.0f;
    std::unique_ptr<StudioView> view_;   // GL objects: made once the context exists
    float view_exposure_ = 0.0f;
    int view_output_ = 0;                  // RenderOutput
    TimingHistory timing_;
    std::uint64_t seen_frames_ = 0;
    double last_change_time_ = 0.0, last_stale_check_ = -1.0;
    StudioInfo info_;
    StudioActions actions_;
    std::vector<std::unique_ptr<Panel>> panels_;
    std::vector<std::string> dropped_;
    bool imgui_ready_ = false;
};

}  // namespace lc
