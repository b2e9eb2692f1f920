#include "apps/studio/studio_app.h"
#include "apps/common/scene_setup.h"

#include "apps/studio/screenshot.h"
#include "apps/studio/studio_export.h"
#include "engine/camera.h"
#include "engine/log.h"
#include "gi/vrlm_marker.h"

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <imgui_internal.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace lc {
namespace {

bool is_gltf(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext == ".gltf" || ext == ".glb";
}

const char* kOverlay = "View";

// SIGINT/SIGTERM close the window like its close button (the server shuts down cleanly).
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

}  // namespace

StudioApp::StudioApp(StudioOptions options, Scene scene) : options_(std::move(options)) {
    GlContextOptions gl;
    gl.backend = GlBackend::Glfw;
    gl.width = options_.width;
    gl.height = options_.height;
    gl.title = "lightcast studio";
    context_ = GlContext::create(gl);
    log_info("GL: ", context_->describe());
    GLFWwindow* window = context_->window();
    glfwSwapInterval(options_.frames > 0 ? 0 : 1);

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;   // the tiled layout is the default at every start
    ImGui::StyleColorsDark();
    ImGui::GetStyle().WindowRounding = 0.0f;
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 450");
    imgui_ready_ = true;
    glfwSetWindowUserPointer(window, this);
    glfwSetDropCallback(window, &StudioApp::on_drop);

    view_ = std::make_unique<StudioView>();
    panels_.push_back(make_scene_panel());
    panels_.push_back(make_session_panel());
    panels_.push_back(make_lightmap_panel());
    panels_.push_back(make_markmap_panel());
    panels_.push_back(make_tsg_panel());
    panels_.push_back(make_voxels_panel());
    panels_.push_back(make_timing_panel());

    if (options_.serve_port) scene_root_.emplace("studio");
    AtlasStats atlas;
    Scene atlased = atlas_for_studio(scene, options_.bake.lightmap, &atlas);
    session_ = std::make_unique<StudioSession>(std::move(atlased), atlas, settings_for(options_.bake));
    source_ = std::move(scene);
    info_.scene_path = options_.scene;
    camera_.reset(session_->scene(), choose_camera(session_->scene(), {}));
    if (options_.serve_port) {
        info_.url = cat("http://", options_.bind, ":", session_->server().port(), "/");
        std::printf("lightcast-studio serving %s on %s (WebSocket /ws)\n", options_.scene.c_str(), info_.url.c_str());
        std::fflush(stdout);
    }
}

StudioApp::~StudioApp() {
    panels_.clear();
    view_.reset();
    session_.reset();
    if (imgui_ready_) {
        ImGui_ImplOpenGL3_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
    }
}

SessionSettings StudioApp::settings_for(const BakeOptions& bake) const {
    SessionSettings s;
    s.bake = bake;
    s.listen = options_.serve_port.has_value();
    s.token = options_.token;
    s.refine = options_.refine.on;
    s.refine_ms = options_.refine.budget_ms;
    s.refine_options = options_.refine.options;
    if (s.listen) {
        s.network.bind = options_.bind;
        s.network.port = *options_.serve_port;
        s.network.web_root = options_.web_root;
        s.network.scene_root = scene_root_->path.string();
    }
    return s;
}

void StudioApp::report(std::string message, bool error) {
    (error ? log_error(message) : log_info(message));
    info_.message = std::move(message);
    info_.message_is_error = error;
}

void StudioApp::rebuild(Scene source, BakeOptions bake, std::string path) {
    AtlasStats atlas;
    Scene atlased;
    try {
        atlased = atlas_for_studio(source, bake.lightmap, &atlas);
    } catch (const std::exception& e) {
        return report(cat(path, ": ", e.what()), true);
    }
    // The old server must release its port before the new one listens.
    const std::vector<Light> old_lights = session_->lights();
    const BakeOptions old_bake = session_->settings().bake;
    session_.reset();
    try {
        session_ = std::make_unique<StudioSession>(std::move(atlased), atlas, settings_for(bake));
    } catch (const std::exception& e) {
        report(cat(path, ": ", e.what(), " (kept the previous scene)"), true);
        source_.lights = old_lights;
        Scene again = atlas_for_studio(source_, old_bake.lightmap, &atlas);
        session_ = std::make_unique<StudioSession>(std::move(again), atlas, settings_for(old_bake));
        ++info_.session_id;
        return;
    }
    const bool new_scene = path != info_.scene_path;
    source_ = std::move(source);
    info_.scene_path = path;
    ++info_.session_id;
    timing_.clear();
    seen_frames_ = 0;
    last_stale_check_ = -1.0;
    sent_camera_ = ~0u;
    if (new_scene) camera_.reset(session_->scene(), choose_camera(session_->scene(), {}));
    report(cat("loaded ", path, " (", bake.lightmap, "^2 lightmap, ", bake.voxels, "^3 voxels, ",
               session_->valid_texels(), " valid texels)"),
           false);
}

void StudioApp::carry_out_actions() {
    for (const std::string& path : dropped_) {
        if (is_gltf(path)) actions_.open_scene = path;
        else report(cat(path, ": not a glTF file (drop a .gltf or .glb)"), true);
    }
    dropped_.clear();
    if (auto path = std::exchange(actions_.open_scene, std::nullopt)) {
        try {
            Scene s = load_studio_scene(*path, {}, false);
            rebuild(std::move(s), session_->settings().bake, *path);
        } catch (const std::exception& e) {
            report(e.what(), true);
        }
    }
    if (auto bake = std::exchange(actions_.apply_bake, std::nullopt)) {
        Scene s = source_;
        s.lights = session_->lights();
        rebuild(std::move(s), *bake, info_.scene_path);
    }
    if (auto dir = std::exchange(actions_.export_dir, std::nullopt)) {
        try {
            report(bake_and_export(*session_, camera_.eye(), *dir).summary(), false);
        } catch (const std::exception& e) {
            report(cat("export: ", e.what()), true);
        }
    }
}

void StudioApp::on_drop(GLFWwindow* window, int count, const char** paths) {
    auto* app = static_cast<StudioApp*>(glfwGetWindowUserPointer(window));
    for (int i = 0; i < count; ++i) app->dropped_.emplace_back(paths[i]);
}

void StudioApp::handle_input(const ViewRect& view, float dt) {
    const ImGuiIO& io = ImGui::GetIO();
    if (!io.WantCaptureMouse && view.contains(io.MousePos.x, io.MousePos.y)) {
        if (io.MouseDown[0]) camera_.orbit(io.MouseDelta.x, io.MouseDelta.y);
        if (io.MouseDown[1] || io.MouseDown[2]) camera_.pan(io.MouseDelta.x, io.MouseDelta.y);
        camera_.dolly(io.MouseWheel);
    }
    if (io.WantCaptureKeyboard) return;
    GLFWwindow* w = context_->window();
    auto down = [&](int key) { return glfwGetKey(w, key) == GLFW_PRESS ? 1.0f : 0.0f; };
    const glm::vec3 move(down(GLFW_KEY_D) - down(GLFW_KEY_A), down(GLFW_KEY_E) - down(GLFW_KEY_Q),
                         down(GLFW_KEY_W) - down(GLFW_KEY_S));
    camera_.fly(move, dt, down(GLFW_KEY_LEFT_SHIFT) > 0.0f);
    if (down(GLFW_KEY_HOME) > 0.0f) camera_.reset(session_->scene(), choose_camera(session_->scene(), {}));
}

void StudioApp::update_server(float aspect) {
    RenderServer& server = session_->server();
    // Only a moved camera is sent: an unchanged pose would still count as a
    // camera move and recompute the specular part every frame.
    if (camera_.version() != sent_camera_ || aspect != sent_aspect_) {
        server.set_local_camera(camera_.pose(glfwGetTime(), aspect));
        sent_camera_ = camera_.version();
        sent_aspect_ = aspect;
    }
    server.step(0);
    const double now = glfwGetTime();
    if (server.frames_computed() != seen_frames_) {
        seen_frames_ = server.frames_computed();
        timing_.add(seen_frames_, server.last_frame());
        if (server.last_frame().marked > 0) last_change_time_ = now;
    }
    info_.lightmap_age_s = now - last_change_time_;
    // The fill's progress: a read-back, so twice a second while lights settle.
    const Strategy s = server.last_frame().strategy;
    const bool settling = s == Strategy::LightChange || s == Strategy::Fill || info_.stale_texels > 0;
    if (last_stale_check_ < 0.0 || (settling && now - last_stale_check_ > 0.5)) {
        info_.stale_texels = server.baker().count_stale();
        last_stale_check_ = now;
    }
}

void StudioApp::draw_overlay(const ViewRect& view, int cond) {
    ImGui::SetNextWindowPos(ImVec2(view.x + 8.0f, view.y + 8.0f), cond);
    ImGui::SetNextWindowBgAlpha(0.55f);
    const ImGuiWindowFlags flags = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing;
    if (ImGui::Begin(kOverlay, nullptr, flags)) {
        static const char* kOutputs[] = {"combined", "direct", "indirect", "albedo"};
        ImGui::SetNextItemWidth(110.0f);
        ImGui::Combo("##output", &view_output_, kOutputs, IM_ARRAYSIZE(kOutputs));
        ImGui::SameLine();
        ImGui::SetNextItemWidth(150.0f);
        ImGui::SliderFloat("##view-ev", &view_exposure_, -6.0f, 6.0f, "exposure %+.1f EV");
        ImGui::TextDisabled("LMB orbit, RMB pan, wheel dolly, WASD/QE fly, Home reset");
        const glm::vec3 e = camera_.eye();
        ImGui::TextDisabled("eye %.2f %.2f %.2f", e.x, e.y, e.z);
    }
    ImGui::End();
}

void StudioApp::draw_panels(const StudioLayout& layout, bool relayout) {
    const int cond = relayout ? ImGuiCond_Always : ImGuiCond_FirstUseEver;
    PanelContext ctx{*session_, camera_, timing_, info_, actions_};
    for (const auto& panel : panels_) {
        const ViewRect& r = layout.panels.at(panel->title());
        ImGui::SetNextWindowPos(ImVec2(static_cast<float>(r.x), static_cast<float>(r.y)), cond);
        ImGui::SetNextWindowSize(ImVec2(static_cast<float>(r.width), static_cast<float>(r.height)), cond);
        if (ImGui::Begin(panel->title(), nullptr, ImGuiWindowFlags_NoSavedSettings)) panel->draw(ctx);
        ImGui::End();
    }
    draw_overlay(layout.view, cond);
}

std::vector<std::string> StudioApp::drawn_windows() const {
    // ImGui's own record of this frame: open (not collapsed or hidden)
    // top-level windows that produced geometry.
    std::vector<std::string> names;
    std::vector<std::string> wanted;
    for (const auto& p : panels_) wanted.emplace_back(p->title());
    wanted.emplace_back(kOverlay);
    for (const std::string& name : wanted) {
        const ImGuiWindow* w = ImGui::FindWindowByName(name.c_str());
        if (w && w->Active && !w->Hidden && !w->Collapsed && w->DrawList->VtxBuffer.Size > 0) names.push_back(name);
    }
    return names;
}

int StudioApp::finish_frames(const ViewRect& view_pixels) {
    int status = 0;
    const std::vector<std::string> drawn = drawn_windows();
    std::string list;
    for (const std::string& n : drawn) list += (list.empty() ? "" : ", ") + n;
    std::printf("studio: panels drawn: %s\n", list.c_str());
    int fb_w = 0, fb_h = 0;
    glfwGetFramebufferSize(context_->window(), &fb_w, &fb_h);
    ByteImage shot = read_window(fb_w, fb_h);
    if (!options_.screenshot.empty()) {
        write_png(options_.screenshot, shot);
        shot = read_png(options_.screenshot);   // the check looks at the file as written
    }
    const std::size_t colours = distinct_colours(shot), view_colours = distinct_colours(shot, view_pixels);
    std::printf("studio: %s%s%s%dx%d, %zu distinct colours, 3D view %zu distinct colours\n",
                options_.screenshot.empty() ? "window " : "screenshot ", options_.screenshot.c_str(), options_.screenshot.empty() ? "" : ", ",
                shot.width, shot.height, colours, view_colours);
    if (options_.check) {
        std::vector<std::string> problems;
        const std::size_t expected = panels_.size() + 1;
        if (drawn.size() != expected) problems.push_back(cat(drawn.size(), " of ", expected, " windows drawn"));
        if (colours < 512) problems.push_back(cat("only ", colours, " distinct colours in the window"));
        if (view_colours < 64) problems.push_back(cat("the 3D view has only ", view_colours, " distinct colours"));
        for (const std::string& p : problems) log_error("studio check: ", p);
        std::printf("studio: check %s\n", problems.empty() ? "passed" : "FAILED");
        if (!problems.empty()) status = 1;
    }
    if (!options_.export_dir.empty()) {
        const ExportResult r = bake_and_export(*session_, camera_.eye(), options_.export_dir);
        std::printf("studio: %s\n", r.summary().c_str());
    }
    std::fflush(stdout);
    return status;
}

int StudioApp::run() {
    GLFWwindow* window = context_->window();
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    int frame = 0, last_w = 0, last_h = 0;
    double last_time = glfwGetTime(), fps_time = last_time;
    int fps_frames = 0;
    while (!glfwWindowShouldClose(window) && !g_stop) {
        carry_out_actions();
        glfwPollEvents();
        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        const ImGuiIO& io = ImGui::GetIO();
        const int w = static_cast<int>(io.DisplaySize.x), h = static_cast<int>(io.DisplaySize.y);
        const bool relayout = w != last_w || h != last_h;
        last_w = w;
        last_h = h;
        const StudioLayout layout = tile_layout(w, h);
        const double now = glfwGetTime();
        handle_input(layout.view, static_cast<float>(now - last_time));
        last_time = now;
        if (++fps_frames, now - fps_time > 0.5) {
            info_.studio_fps = fps_frames / (now - fps_time);
            fps_time = now;
            fps_frames = 0;
        }
        update_server(static_cast<float>(layout.view.width) / std::max(layout.view.height, 1));
        draw_panels(layout, relayout);
        ImGui::Render();

        int fb_w = 0, fb_h = 0;
        glfwGetFramebufferSize(window, &fb_w, &fb_h);
        const ImVec2 scale = io.DisplayFramebufferScale;
        const ViewRect view_px{static_cast<int>(layout.view.x * scale.x), static_cast<int>(layout.view.y * scale.y),
                               static_cast<int>(layout.view.width * scale.x),
                               static_cast<int>(layout.view.height * scale.y)};
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        glViewport(0, 0, fb_w, fb_h);
        glClearColor(0.08f, 0.08f, 0.09f, 1.0f);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        DirectRenderer& renderer = session_->renderer();
        renderer.set_output(static_cast<RenderOutput>(view_output_));
        const Camera camera = camera_of_pose(camera_.pose(now, static_cast<float>(view_px.width) / std::max(view_px.height, 1)),
                                             session_->scene());
        view_->draw(renderer, camera, view_px, fb_h, view_exposure_);
        info_.view_ms = view_->last_ms();
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());

        if (options_.frames > 0 && ++frame >= options_.frames) return finish_frames(view_px);
        glfwSwapBuffers(window);
    }
    if (session_->settings().listen) {
        log_info("shutting down: closing ", session_->server().clients(), " client(s)");
        session_->server().shutdown();
    }
    return 0;
}

}  // namespace lc
