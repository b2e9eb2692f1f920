// Session panel: what the render server is doing: the strategy of the last
// frame, marked texels, the diffuse fill's progress after a light change,
// connected clients, bitrate and the lightmap's age.
#include "apps/studio/panels/panel.h"

#include <imgui.h>

namespace lc {

namespace {

class SessionPanel final : public Panel {
public:
    const char* title() const override { return "Session"; }

    void draw(PanelContext& ctx) override {
        const RenderServer& s = ctx.session.server();
        const FrameStats& f = s.last_frame();
        const std::size_t valid = ctx.session.valid_texels();
        ImGui::Text("strategy  %s", to_string(f.strategy));
        ImGui::Text("marked    %zu  (diffuse %zu, specular %zu)", f.marked, f.marked_diffuse, f.marked_specular);
        const float fill = valid ? 1.0f - static_cast<float>(ctx.info.stale_texels) / valid : 1.0f;
        char overlay[64];
        std::snprintf(overlay, sizeof(overlay), "fill %.1f%% (%zu stale)", fill * 100.0f, ctx.info.stale_texels);
        ImGui::ProgressBar(fill, ImVec2(-1.0f, 0.0f), overlay);
        ImGui::Text("frames    %llu computed, %llu encoded", static_cast<unsigned long long>(s.frames_computed()),
                    static_cast<unsigned long long>(s.frames_encoded()));
        ImGui::Text("lightmap  %d^2, %zu valid texels", ctx.session.settings().bake.lightmap, valid);
        ImGui::Text("age       %.2f s since texels last changed", ctx.info.lightmap_age_s);
        if (ctx.info.url.empty()) {
            ImGui::TextDisabled("not serving (start with --serve PORT)");
        } else {
            ImGui::Text("serving   %s", ctx.info.url.c_str());
            ImGui::Text("clients   %zu, %.0f kbit/s average", s.clients(), s.bitrate_kbps());
            ImGui::Text("codec     %s", s.codec_string().c_str());
        }
        ImGui::Text("studio    %.1f fps, view %.1f ms", ctx.info.studio_fps, ctx.info.view_ms);
    }
};

}  // namespace

std::unique_ptr<Panel> make_session_panel() { return std::make_unique<SessionPanel>(); }

}  // namespace lc
