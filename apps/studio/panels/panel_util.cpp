#include "apps/studio/panels/panel_util.h"

#include <imgui.h>

#include <algorithm>
#include <cstdint>

namespace lc {

std::optional<glm::ivec2> show_texture(GLuint texture, int width, int height, float max_height) {
    if (width <= 0 || height <= 0) return std::nullopt;
    const ImVec2 avail = ImGui::GetContentRegionAvail();
    float h = avail.y - 2.0f;
    if (max_height > 0.0f) h = std::min(h, max_height);
    const float scale = std::max(std::min(avail.x / width, h / height), 0.05f);
    const ImVec2 size(width * scale, height * scale);
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(texture)), size);
    if (!ImGui::IsItemHovered()) return std::nullopt;
    const ImVec2 m = ImGui::GetMousePos();
    const int x = std::clamp(static_cast<int>((m.x - origin.x) / scale), 0, width - 1);
    const int y = std::clamp(static_cast<int>((m.y - origin.y) / scale), 0, height - 1);
    return glm::ivec2(x, y);
}

namespace {

// Keeps GL_PACK_ALIGNMENT as the caller had it.
class PackAlignment {
public:
    PackAlignment() { glGetIntegerv(GL_PACK_ALIGNMENT, &saved_); glPixelStorei(GL_PACK_ALIGNMENT, 1); }
    ~PackAlignment() { glPixelStorei(GL_PACK_ALIGNMENT, saved_); }

private:
    GLint saved_ = 4;
};

}  // namespace

glm::vec4 read_texel(GLuint texture, glm::ivec2 t) {
    glm::vec4 v(0.0f);
    PackAlignment pack;
    glGetTextureSubImage(texture, 0, t.x, t.y, 0, 1, 1, 1, GL_RGBA, GL_FLOAT, sizeof(v), &v[0]);
    return v;
}

unsigned read_texel_uint8(GLuint texture, glm::ivec2 t) {
    std::uint8_t v = 0;
    PackAlignment pack;
    glGetTextureSubImage(texture, 0, t.x, t.y, 0, 1, 1, 1, GL_RED_INTEGER, GL_UNSIGNED_BYTE, 1, &v);
    return v;
}

}  // namespace lc
