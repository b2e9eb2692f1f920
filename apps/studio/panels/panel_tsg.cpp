// TSG panel: the texture-space G-buffer's world position (normalised to the
// scene bounds), normal, albedo, material and validity, one at a time.
#include "apps/studio/panels/panel.h"
#include "apps/studio/panels/panel_util.h"
#include "apps/studio/texture_views.h"

#include <imgui.h>

#include <utility>

namespace lc {
namespace {

class TsgPanel final : public Panel {
public:
    const char* title() const override { return "TSG"; }

    void draw(PanelContext& ctx) override {
        const TexelGBuffer& tsg = ctx.session.server().baker().tsg();
        static const char* kChannels[] = {"position", "normal", "albedo", "material (r rough, g metal)", "validity"};
        ImGui::SetNextItemWidth(-1.0f);
        ImGui::Combo("##channel", &channel_, kChannels, IM_ARRAYSIZE(kChannels));
        // The TSG changes only with the geometry, i.e. with the session.
        const auto key = std::make_pair(ctx.info.session_id, channel_);
        if (key != key_) view_.run(tsg, static_cast<TsgChannel>(channel_), ctx.session.scene().bounds());
        key_ = key;
        const int n = tsg.resolution();
        if (auto t = show_texture(view_.texture(), n, n)) {
            const GLuint source[] = {tsg.position(), tsg.normal(), tsg.albedo(), tsg.material(), tsg.position()};
            const glm::vec4 v = read_texel(source[channel_], *t);
            if (channel_ == 4)
                ImGui::SetTooltip("texel %d, %d: validity %.1f", t->x, t->y, v.w);
            else
                ImGui::SetTooltip("texel %d, %d: %.4f %.4f %.4f", t->x, t->y, v.x, v.y, v.z);
        }
    }

private:
    TsgView view_;
    std::pair<std::uint64_t, int> key_{~0ull, 0};
    int channel_ = 0;
};

}  // namespace

std::unique_ptr<Panel> make_tsg_panel() { return std::make_unique<TsgPanel>(); }

}  // namespace lc
