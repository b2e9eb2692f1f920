// Voxels panel: a slice viewer of the voxel volume (albedo, injected
// radiance, opacity) along x, y or z at any mip level of the radiance.
#include "apps/studio/panels/panel.h"
#include "apps/studio/panels/panel_util.h"
#include "apps/studio/texture_views.h"

#include <imgui.h>

#include <algorithm>
#include <tuple>

namespace lc {
namespace {

class VoxelsPanel final : public Panel {
public:
    const char* title() const override { return "Voxels"; }

    void draw(PanelContext& ctx) override {
        const LightmapBaker& baker = ctx.session.server().baker();
        const VoxelGrid& grid = baker.grid();
        const int levels = std::max(grid.levels(), 1);
        if (ctx.info.session_id != session_id_) {   // a new scene or grid: start in the middle
            session_id_ = ctx.info.session_id;
            slice_.level = 0;
            slice_.slice = grid.resolution / 2;
        }

        ImGui::BeginGroup();
        ImGui::PushItemWidth(std::min(ImGui::GetContentRegionAvail().x * 0.3f, 120.0f));
        int channel = static_cast<int>(slice_.channel);
        static const char* kChannels[] = {"albedo", "radiance", "opacity"};
        ImGui::Combo("volume", &channel, kChannels, IM_ARRAYSIZE(kChannels));
        slice_.channel = static_cast<VoxelChannel>(channel);
        ImGui::RadioButton("x", &slice_.axis, 0);
        ImGui::SameLine();
        ImGui::RadioButton("y", &slice_.axis, 1);
        ImGui::SameLine();
        ImGui::RadioButton("z", &slice_.axis, 2);
        ImGui::SameLine();
        ImGui::TextUnformatted("axis");
        const bool albedo = slice_.channel == VoxelChannel::Albedo;
        const int previous_size = std::max(grid.resolution >> slice_.level, 1);
        if (albedo) {
            ImGui::BeginDisabled();
            int zero = 0;
            ImGui::SliderInt("mip", &zero, 0, 0);
            ImGui::EndDisabled();
        } else {
            ImGui::SliderInt("mip", &slice_.level, 0, levels - 1);
        }
        const int level = albedo ? 0 : std::clamp(slice_.level, 0, levels - 1);
        const int size = std::max(grid.resolution >> level, 1);
        if (size != previous_size) slice_.slice = slice_.slice * size / previous_size;   // keep the place
        slice_.slice = std::clamp(slice_.slice, 0, size - 1);
        ImGui::SliderInt("slice", &slice_.slice, 0, size - 1);
        if (!albedo) ImGui::SliderFloat("EV", &slice_.exposure_ev, -8.0f, 8.0f, "%+.1f");
        ImGui::PopItemWidth();
        const float world = grid.origin[slice_.axis] + (slice_.slice + 0.5f) * grid.size / size;
        ImGui::Text("%d^3, %c = %.3f", size, "xyz"[slice_.axis], world);
        ImGui::Text("voxel %.4f", grid.voxel_size() * (1 << level));
        ImGui::Text("%d mip levels", levels);
        ImGui::EndGroup();
        ImGui::SameLine();

        VoxelSlice s = slice_;
        s.level = level;
        // Radiance changes with a light edit, i.e. only in frames the server runs.
        const auto key = std::make_tuple(ctx.info.session_id, ctx.session.server().frames_computed(),
                                         static_cast<int>(s.channel), s.axis, s.slice, s.level, s.exposure_ev);
        if (key != key_) view_.run(baker.voxelizer().albedo_opacity(), baker.radiance(), grid.resolution, s);
        key_ = key;
        ImGui::BeginGroup();
        show_texture(view_.texture(), view_.size(), view_.size());
        ImGui::EndGroup();
    }

private:
    VoxelSliceView view_;
    std::tuple<std::uint64_t, std::uint64_t, int, int, int, int, float> key_{~0ull, 0, 0, 0, 0, 0, 0.0f};
    VoxelSlice slice_{VoxelChannel::Radiance, 2, 0, 0, 2.0f};
    std::uint64_t session_id_ = ~0ull;
};

}  // namespace

std::unique_ptr<Panel> make_voxels_panel() { return std::make_unique<VoxelsPanel>(); }

}  // namespace lc
