// Lightmap panel: the shared lightmap's RGB (diffuse irradiance / pi) or A
// (specular luminance for the studio's view), with exposure and chart
// outlines; hovering reads back only the texel under the mouse.
#include "apps/studio/panels/panel.h"
#include "apps/studio/panels/panel_util.h"
#include "apps/studio/texture_views.h"

#include <imgui.h>

#include <tuple>

namespace lc {
namespace {

class LightmapPanel final : public Panel {
public:
    const char* title() const override { return "Lightmap"; }

    void draw(PanelContext& ctx) override {
        const LightmapBaker& baker = ctx.session.server().baker();
        const int n = ctx.session.settings().bake.lightmap;
        ImGui::RadioButton("RGB", &part_, 0);
        ImGui::SameLine();
        ImGui::RadioButton("A", &part_, 1);
        ImGui::SameLine();
        ImGui::Checkbox("charts", &outline_);
        ImGui::SameLine();
        ImGui::SetNextItemWidth(-1.0f);
        ImGui::SliderFloat("##exposure", &exposure_, -6.0f, 6.0f, "exposure %+.1f EV");
        // Converted again only when the lightmap or a setting changed.
        const auto key = std::make_tuple(ctx.info.session_id, ctx.session.server().frames_computed(), part_, outline_,
                                         exposure_);
        if (key != key_) view_.run(baker.lightmap(), baker.tsg().position(), n, part_ == 1, exposure_, outline_);
        key_ = key;
        if (auto t = show_texture(view_.texture(), n, n)) {
            const glm::vec4 v = read_texel(baker.lightmap(), *t);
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
    LightmapView view_;
    std::tuple<std::uint64_t, std::uint64_t, int, bool, float> key_{~0ull, 0, 0, false, 0.0f};
    int part_ = 0;
    bool outline_ = false;
    float exposure_ = 1.0f;
};

}  // namespace

std::unique_ptr<Panel> make_lightmap_panel() { return std::make_unique<LightmapPanel>(); }

}  // namespace lc
