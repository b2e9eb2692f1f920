// Lightmap panel: the shared lightmap's RGB (diffuse irradiance / pi) or A
// (specular luminance for the studio's view), with exposure and chart
// outlines; hovering reads back only the texel under the mouse. With
// refinement on (--refine on): the published lightmap, heat maps of the
// paths per texel and of their relative SE, and a live plot of the expected
// error of what is published (read back once a second).
#include "apps/studio/panels/panel.h"
#include "apps/studio/panels/panel_util.h"
#include "apps/studio/texture_views.h"

#include <imgui.h>

#include <chrono>
#include <deque>
#include <tuple>
#include <vector>

namespace lc {
namespace {

class LightmapPanel final : public Panel {
public:
    const char* title() const override { return "Lightmap"; }

    void draw(PanelContext& ctx) override {
        const RenderServer& server = ctx.session.server();
        const LightmapBaker& baker = server.baker();
        const LightmapRefiner* refiner = server.refiner();
        const GLuint lightmap = server.published_lightmap();
        const int n = ctx.session.settings().bake.lightmap;
        ImGui::RadioButton("RGB", &part_, 0);
        ImGui::SameLine();
        ImGui::RadioButton("A", &part_, 1);
        ImGui::SameLine();
        if (refiner) {
            ImGui::RadioButton("paths", &part_, 2);
            ImGui::SameLine();
            ImGui::RadioButton("SE", &part_, 3);
            ImGui::SameLine();
        } else if (part_ > 1) {
            part_ = 0;
        }
        ImGui::Checkbox("charts", &outline_);
        ImGui::SameLine();
        ImGui::SetNextItemWidth(-1.0f);
        ImGui::SliderFloat("##exposure", &exposure_, -6.0f, 6.0f, "exposure %+.1f EV");
        // Converted again only when the lightmap or a setting changed.
        const auto key = std::make_tuple(ctx.info.session_id, ctx.session.server().frames_computed(), part_, outline_,
                                         exposure_);
        if (refiner) draw_refinement(*refiner, ctx.info.session_id);
        if (key != key_) {
            if (part_ <= 1) view_.run(lightmap, baker.tsg().position(), n, part_ == 1, exposure_, outline_);
            else refine_view_.run(*refiner, n, part_ - 2);
        }
        key_ = key;
        if (auto t = show_texture(part_ <= 1 ? view_.texture() : refine_view_.texture(), n, n)) {
            const glm::vec4 v = read_texel(lightmap, *t);
            const glm::vec4 p = read_texel(baker.tsg().position(), *t);
            ImGui::BeginTooltip();
            ImGui::Text("texel %d, %d  (u %.4f, v %.4f)", t->x, t->y, (t->x + 0.5f) / n, (t->y + 0.5f) / n);
            ImGui::Text("RGB %.4f %.4f %.4f  (irradiance / pi)", v.r, v.g, v.b);
            ImGui::Text("A   %.4f  (specular luminance)", v.a);
            if (p.w > 0.0f)
                ImGui::Text("surface %.3f %.3f %.3f  (%s)", p.x, p.y, p.z, p.w >= 1.0f ? "inside" : "edge texel");
            else
                ImGui::TextUnformatted("no surface (padding)");
            ImGui::EndTooltip();
        }
    }

private:
    // A line of figures and the plot; the summary is read back once a second.
    void draw_refinement(const LightmapRefiner& refiner, std::uint64_t session) {
        const auto now = std::chrono::steady_clock::now();
        if (session != plot_session_) {
            history_.clear();
            plot_session_ = session;
        }
        if (now >= next_summary_) {
            summary_ = refiner.summarize();
            history_.push_back(float(summary_.expected_relative_error));
            if (history_.size() > 300) history_.pop_front();
            next_summary_ = now + std::chrono::seconds(1);
        }
        ImGui::Text("refinement: %.1f paths/texel, %zu of %zu texels open%s, cone tracer error %.3f (measured)",
                    summary_.mean_paths, summary_.open, summary_.texels, refiner.converged() ? " (converged)" : "",
                    refiner.vct_rel_error());
        const std::vector<float> values(history_.begin(), history_.end());
        char label[64];
        std::snprintf(label, sizeof label, "expected error %.3f", summary_.expected_relative_error);
        ImGui::PlotLines("##refine_error", values.data(), int(values.size()), 0, label, 0.0f, FLT_MAX, ImVec2(-1.0f, 60.0f));
    }

    LightmapView view_;
    RefineView refine_view_;
    RefineSummary summary_;
    std::deque<float> history_;
    std::uint64_t plot_session_ = ~0ull;
    std::chrono::steady_clock::time_point next_summary_{};
    std::tuple<std::uint64_t, std::uint64_t, int, bool, float> key_{~0ull, 0, 0, false, 0.0f};
    int part_ = 0;
    bool outline_ = false;
    float exposure_ = 1.0f;
};

}  // namespace

std::unique_ptr<Panel> make_lightmap_panel() { return std::make_unique<LightmapPanel>(); }

}  // namespace lc
