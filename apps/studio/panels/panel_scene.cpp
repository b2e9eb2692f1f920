// Scene panel: open another glTF (a path field; files can also be dropped on
// the window), edit the lights (applied live through the render server), the
// GI settings ("Apply" rebuilds the server), and bake + export.
#include "apps/studio/panels/panel.h"
#include "engine/log.h"

#include <glm/gtc/type_ptr.hpp>
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>

namespace lc {
namespace {

const char* kTypes[] = {"directional", "point", "spot"};

int index_of(const int* values, int count, int value) {
    for (int i = 0; i < count; ++i)
        if (values[i] == value) return i;
    return 0;
}

class ScenePanel final : public Panel {
public:
    const char* title() const override { return "Scene"; }

    void draw(PanelContext& ctx) override {
        if (ctx.info.session_id != session_id_) {
            session_id_ = ctx.info.session_id;
            path_ = ctx.info.scene_path;
            bake_ = ctx.session.settings().bake;
            selected_ = 0;
        }
        open_section(ctx);
        if (!ctx.info.message.empty()) {   // the last action's result, where it is seen
            const ImVec4 colour = ctx.info.message_is_error ? ImVec4(1.0f, 0.45f, 0.4f, 1) : ImVec4(0.6f, 0.9f, 0.6f, 1);
            ImGui::PushStyleColor(ImGuiCol_Text, colour);
            ImGui::TextWrapped("%s", ctx.info.message.c_str());
            ImGui::PopStyleColor();
        }
        if (ImGui::CollapsingHeader("Lights", ImGuiTreeNodeFlags_DefaultOpen)) lights_section(ctx);
        if (ImGui::CollapsingHeader("GI settings", ImGuiTreeNodeFlags_DefaultOpen)) gi_section(ctx);
        if (ImGui::CollapsingHeader("Bake and export", ImGuiTreeNodeFlags_DefaultOpen)) export_section(ctx);
    }

private:
    void open_section(PanelContext& ctx) {
        ImGui::SetNextItemWidth(-60.0f);
        const bool enter = ImGui::InputText("##path", &path_, ImGuiInputTextFlags_EnterReturnsTrue);
        ImGui::SameLine();
        if ((ImGui::Button("Open", ImVec2(-1.0f, 0.0f)) || enter) && !path_.empty()) ctx.actions.open_scene = path_;
        const Scene& s = ctx.session.scene();
        const AtlasStats& a = ctx.session.atlas();
        ImGui::TextDisabled("drop a .gltf/.glb on the window to open it");
        ImGui::Text("%zu meshes, %zu triangles, %zu materials", s.meshes.size(), s.triangle_count(), s.materials.size());
        ImGui::Text("atlas %d charts, %.1f%% used%s", a.charts, a.utilization * 100.0, a.generated ? "" : " (own uv1)");
    }

    void lights_section(PanelContext& ctx) {
        std::vector<Light> lights = ctx.session.lights();
        bool changed = false;
        ImGui::BeginChild("light-list", ImVec2(0.0f, 4.0f * ImGui::GetTextLineHeightWithSpacing()), true);
        for (int i = 0; i < static_cast<int>(lights.size()); ++i) {
            const std::string label = cat(i, ": ", kTypes[static_cast<int>(lights[i].type)], " ",
                                          lights[i].name.empty() ? "(unnamed)" : lights[i].name, "##light", i);
            if (ImGui::Selectable(label.c_str(), selected_ == i)) selected_ = i;
        }
        ImGui::EndChild();
        if (ImGui::Button("Add point") && lights.size() < static_cast<std::size_t>(kMaxLights)) {
            Light l;
            l.name = "studio-light";
            l.position = ctx.session.scene().bounds().center();
            l.intensity = 5.0f;
            lights.push_back(l);
            selected_ = static_cast<int>(lights.size()) - 1;
            changed = true;
        }
        ImGui::SameLine();
        if (ImGui::Button("Remove") && selected_ >= 0 && selected_ < static_cast<int>(lights.size())) {
            lights.erase(lights.begin() + selected_);
            selected_ = std::max(0, selected_ - 1);
            changed = true;
        }
        if (selected_ >= 0 && selected_ < static_cast<int>(lights.size())) changed |= edit_light(lights[selected_], ctx);
        if (changed) ctx.session.set_lights(std::move(lights));
    }

    static bool edit_light(Light& l, const PanelContext& ctx) {
        bool changed = false;
        const float speed = std::max(ctx.session.scene().bounds().radius(), 1e-3f) * 0.005f;
        int type = static_cast<int>(l.type);
        ImGui::PushItemWidth(-80.0f);
        if (ImGui::Combo("type", &type, kTypes, IM_ARRAYSIZE(kTypes))) {
            l.type = static_cast<LightType>(type);
            changed = true;
        }
        if (l.type != LightType::Directional) changed |= ImGui::DragFloat3("position", glm::value_ptr(l.position), speed);
        if (l.type != LightType::Point) {
            glm::vec3 d = l.direction;
            if (ImGui::DragFloat3("direction", glm::value_ptr(d), 0.01f, -1.0f, 1.0f) && glm::length(d) > 1e-4f) {
                l.direction = glm::normalize(d);
                changed = true;
            }
        }
        changed |= ImGui::ColorEdit3("colour", glm::value_ptr(l.color), ImGuiColorEditFlags_Float);
        changed |= ImGui::DragFloat("intensity", &l.intensity, 0.05f, 0.0f, 1e6f,
                                    l.type == LightType::Directional ? "%.2f lux" : "%.2f cd");
        if (l.type != LightType::Directional)
            changed |= ImGui::DragFloat("range", &l.range, speed, 0.0f, 1e6f, l.range > 0.0f ? "%.2f" : "infinite");
        if (l.type == LightType::Spot) {
            float outer = glm::degrees(l.outer_cone), inner = glm::degrees(l.inner_cone);
            if (ImGui::SliderFloat("cone", &outer, 1.0f, 89.0f, "%.1f deg")) {
                l.outer_cone = glm::radians(outer);
                l.inner_cone = std::min(l.inner_cone, l.outer_cone);
                changed = true;
            }
            if (ImGui::SliderFloat("inner", &inner, 0.0f, outer, "%.1f deg")) {
                l.inner_cone = glm::radians(inner);
                changed = true;
            }
        }
        ImGui::PopItemWidth();
        l.intensity = std::max(l.intensity, 0.0f);
        return changed;
    }

    void gi_section(PanelContext& ctx) {
        static const int kVoxels[] = {16, 32, 64, 128, 256};
        static const char* kVoxelNames[] = {"16^3", "32^3", "64^3", "128^3", "256^3"};
        static const int kLightmaps[] = {64, 128, 256, 512, 1024, 2048};
        static const char* kLightmapNames[] = {"64^2", "128^2", "256^2", "512^2", "1024^2", "2048^2"};
        ImGui::PushItemWidth(-80.0f);
        int v = index_of(kVoxels, IM_ARRAYSIZE(kVoxels), bake_.voxels);
        if (ImGui::Combo("voxels", &v, kVoxelNames, IM_ARRAYSIZE(kVoxelNames))) bake_.voxels = kVoxels[v];
        int m = index_of(kLightmaps, IM_ARRAYSIZE(kLightmaps), bake_.lightmap);
        if (ImGui::Combo("lightmap", &m, kLightmapNames, IM_ARRAYSIZE(kLightmapNames))) bake_.lightmap = kLightmaps[m];
        ImGui::SliderInt("cones", &bake_.cones.diffuse_cones, 1, 32);
        ImGui::SliderInt("bounces", &bake_.bounces, 1, 4);
        ImGui::PopItemWidth();
        const BakeOptions& now = ctx.session.settings().bake;
        const bool dirty = bake_.voxels != now.voxels || bake_.lightmap != now.lightmap ||
                           bake_.cones.diffuse_cones != now.cones.diffuse_cones || bake_.bounces != now.bounces;
        if (!dirty) ImGui::BeginDisabled();
        if (ImGui::Button("Apply (rebuild)")) ctx.actions.apply_bake = bake_;
        if (!dirty) ImGui::EndDisabled();
        ImGui::SameLine();
        if (ImGui::Button("Revert")) bake_ = now;
    }

    void export_section(PanelContext& ctx) {
        ImGui::SetNextItemWidth(-1.0f);
        ImGui::InputText("##export", &export_dir_);
        if (ImGui::Button("Bake full lightmap and export", ImVec2(-1.0f, 0.0f)) && !export_dir_.empty())
            ctx.actions.export_dir = export_dir_;
        ImGui::TextDisabled("lightmap.exr, lightmap.png, scene.gltf");
    }

    std::uint64_t session_id_ = ~0ull;
    std::string path_, export_dir_ = "studio-export";
    BakeOptions bake_;
    int selected_ = 0;
};

}  // namespace

std::unique_ptr<Panel> make_scene_panel() { return std::make_unique<ScenePanel>(); }

}  // namespace lc
