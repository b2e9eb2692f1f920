// Timing panel: the render server's per-stage CPU and GPU milliseconds of the
// last frame that did GI work (bars), a scrolling history of the frame totals,
// and each stage group's share over the last N frames (the paper's figure 10).
#include "apps/studio/panels/panel.h"

#include <imgui.h>

#include <algorithm>
#include <cstdio>

namespace lc {
namespace {

void bar(double value, double max, ImVec4 colour) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.2f", value);
    ImGui::PushStyleColor(ImGuiCol_PlotHistogram, colour);
    ImGui::ProgressBar(max > 0.0 ? static_cast<float>(value / max) : 0.0f, ImVec2(-1.0f, 0.0f), text);
    ImGui::PopStyleColor();
}

const ImVec4 kCpu(0.35f, 0.7f, 0.35f, 1.0f), kGpu(0.3f, 0.55f, 0.95f, 1.0f);

class TimingPanel final : public Panel {
public:
    const char* title() const override { return "Timing"; }

    void draw(PanelContext& ctx) override {
        const TimingHistory& h = ctx.timing;
        const FrameRecord* f = h.last_busy();
        const ImVec2 avail = ImGui::GetContentRegionAvail();
        ImGui::BeginChild("current", ImVec2(avail.x * 0.5f, 0.0f));
        if (f) {
            ImGui::Text("frame %llu: %s, %zu texels", static_cast<unsigned long long>(f->frame), to_string(f->strategy),
                        f->marked);
            ImGui::Text("CPU %.1f ms, GPU %.1f ms", f->cpu_ms, f->gpu_ms);
            stage_table(*f);
        } else {
            ImGui::TextUnformatted("no frame yet");
        }
        ImGui::EndChild();
        ImGui::SameLine();
        ImGui::BeginChild("history");
        history(h);
        shares(h);
        ImGui::EndChild();
    }

private:
    static void stage_table(const FrameRecord& f) {
        double max = 0.0;
        for (const auto& [name, t] : f.stages) max = std::max({max, t.cpu_ms, t.gpu_ms});
        if (!ImGui::BeginTable("stages", 3, ImGuiTableFlags_SizingStretchProp)) return;
        ImGui::TableSetupColumn("stage", ImGuiTableColumnFlags_WidthFixed, 70.0f);
        ImGui::TableSetupColumn("CPU ms");
        ImGui::TableSetupColumn("GPU ms");
        ImGui::TableHeadersRow();
        for (const auto& [name, t] : f.stages) {
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(name.c_str());
            ImGui::TableNextColumn();
            bar(t.cpu_ms, max, kCpu);
            ImGui::TableNextColumn();
            bar(t.gpu_ms, max, kGpu);
        }
        ImGui::EndTable();
    }

    void history(const TimingHistory& h) {
        const std::vector<float> gpu = h.totals(240, true);
        float max = 1.0f;
        for (float v : gpu) max = std::max(max, v);
        char overlay[64];
        std::snprintf(overlay, sizeof(overlay), "GPU ms per frame (last %zu, max %.1f)", gpu.size(), max);
        ImGui::PlotLines("##history", gpu.empty() ? nullptr : gpu.data(), static_cast<int>(gpu.size()), 0, overlay,
                         0.0f, max * 1.1f, ImVec2(ImGui::GetContentRegionAvail().x, 60.0f));   // PlotLines takes no -1 width
    }

    void shares(const TimingHistory& h) {
        ImGui::TextUnformatted("shares (CPU | GPU) over");
        ImGui::SameLine();
        ImGui::SetNextItemWidth(-1.0f);
        ImGui::SliderInt("##share-frames", &share_frames_, 10, 600, "%d frames");
        const std::vector<GroupShare> s = h.shares(static_cast<std::size_t>(share_frames_));
        if (!ImGui::BeginTable("shares", 3, ImGuiTableFlags_SizingStretchProp)) return;
        ImGui::TableSetupColumn("group", ImGuiTableColumnFlags_WidthFixed, 84.0f);
        ImGui::TableSetupColumn("CPU");
        ImGui::TableSetupColumn("GPU");
        for (const GroupShare& g : s) {
            if (g.cpu_ms <= 0.0 && g.gpu_ms <= 0.0) continue;
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(g.group.c_str());
            for (auto [share, colour] : {std::pair{g.cpu_share, kCpu}, std::pair{g.gpu_share, kGpu}}) {
                ImGui::TableNextColumn();
                char text[16];
                std::snprintf(text, sizeof(text), "%.1f%%", share * 100.0);
                ImGui::PushStyleColor(ImGuiCol_PlotHistogram, colour);
                ImGui::ProgressBar(static_cast<float>(share), ImVec2(-1.0f, 0.0f), text);
                ImGui::PopStyleColor();
            }
        }
        ImGui::EndTable();
    }

    int share_frames_ = 100;
};

}  // namespace

std::unique_ptr<Panel> make_timing_panel() { return std::make_unique<TimingPanel>(); }

}  // namespace lc
