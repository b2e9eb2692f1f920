// Markmap panel: the VRLM Markmap of the last marking frame as colours per
// bit (specular only, diffuse only, both) and the texel count of each.
#include "apps/studio/panels/panel.h"
#include "apps/studio/panels/panel_util.h"
#include "apps/studio/texture_views.h"
#include "gi/vrlm_marker.h"

#include <imgui.h>

#include <utility>

namespace lc {
namespace {

void legend(const char* label, ImVec4 colour, std::size_t count, std::size_t valid) {
    ImGui::ColorButton(label, colour, ImGuiColorEditFlags_NoTooltip | ImGuiColorEditFlags_NoDragDrop, ImVec2(10, 10));
    ImGui::SameLine();
    ImGui::Text("%s %zu (%.1f%%)", label, count, valid ? 100.0 * count / valid : 0.0);
}

class MarkmapPanel final : public Panel {
public:
    const char* title() const override { return "Markmap"; }

    void draw(PanelContext& ctx) override {
        const LightmapBaker& baker = ctx.session.server().baker();
        const int n = ctx.session.settings().bake.lightmap;
        // The Markmap changes only when the server runs a frame.
        const auto key = std::make_pair(ctx.info.session_id, ctx.session.server().frames_computed());
        if (key != key_) counts_ = view_.run(baker.marker().markmap(), baker.tsg().position(), n);
        key_ = key;
        const MarkCounts& c = counts_;
        legend("specular", ImVec4(0.25f, 0.6f, 1.0f, 1), c.specular_only, c.valid);
        ImGui::SameLine();
        legend("diffuse", ImVec4(1.0f, 0.6f, 0.15f, 1), c.diffuse_only, c.valid);
        legend("both", ImVec4(1.0f, 0.3f, 0.9f, 1), c.both, c.valid);
        ImGui::SameLine();
        ImGui::TextDisabled("| %zu of %zu valid marked", c.specular_only + c.diffuse_only + c.both, c.valid);
        if (auto t = show_texture(view_.texture(), n, n)) {
            const unsigned m = read_texel_uint8(baker.marker().markmap(), *t);
            ImGui::SetTooltip("texel %d, %d: bits %u%u (%s)", t->x, t->y, (m >> 1) & 1u, m & 1u,
                              m == 0 ? "not marked" : m == kMarkSpecular ? "needs specular"
                                                  : m == kMarkDiffuse    ? "needs diffuse"
                                                                         : "needs both");
        }
    }

private:
    MarkmapView view_;
    MarkCounts counts_;
    std::pair<std::uint64_t, std::uint64_t> key_{~0ull, 0};
};

}  // namespace

std::unique_ptr<Panel> make_markmap_panel() { return std::make_unique<MarkmapPanel>(); }

}  // namespace lc
