// Procedural scenes that need no files: the default scene of every command
// and the scenes tests can rely on without ../shared.
#include "engine/log.h"
#include "engine/mesh_builder.h"
#include "engine/scene_loader.h"

#include <glm/gtc/constants.hpp>

namespace lc {
namespace {

Material diffuse(std::string name, glm::vec3 albedo) {
    Material m;
    m.name = std::move(name);
    m.base_color = glm::vec4(albedo, 1.0f);
    m.roughness = 0.9f;
    return m;
}

// The classic Cornell box, 2 m wide, floor at y = 0, open towards +z: red
// left wall, green right wall, white floor, ceiling and back wall, a short
// and a tall block, and a lamp just under the ceiling. The lamp is a spot
// light aimed down (cone 80 degrees) so the ceiling gets only indirect light;
// its small emissive panel shows where it is.
Scene make_cornell() {
    Scene s;
    s.source = "builtin:cornell";
    enum { kWhite, kRed, kGreen, kLamp };
    s.materials = {diffuse("white", {0.73f, 0.73f, 0.73f}), diffuse("red", {0.63f, 0.065f, 0.05f}),
                   diffuse("green", {0.14f, 0.45f, 0.091f}), diffuse("lamp", {0.78f, 0.78f, 0.78f})};
    s.materials[kLamp].emissive = glm::vec3(1.0f, 0.85f, 0.6f);
    s.materials[kLamp].emissive_strength = 1.0f;  // a marker: the spot light carries the power

    const float w = 1.0f, h = 2.0f, d = 1.0f;
    const int div = 4;  // a few cells per wall keep per-vertex work well sampled
    s.meshes.push_back(MeshBuilder("floor", kWhite).quad({-w, 0, d}, {w, 0, d}, {w, 0, -d}, {-w, 0, -d}, div).build());
    s.meshes.push_back(MeshBuilder("ceiling", kWhite).quad({-w, h, -d}, {w, h, -d}, {w, h, d}, {-w, h, d}, div).build());
    s.meshes.push_back(MeshBuilder("back", kWhite).quad({-w, 0, -d}, {w, 0, -d}, {w, h, -d}, {-w, h, -d}, div).build());
    s.meshes.push_back(MeshBuilder("left", kRed).quad({-w, 0, d}, {-w, 0, -d}, {-w, h, -d}, {-w, h, d}, div).build());
    s.meshes.push_back(MeshBuilder("right", kGreen).quad({w, 0, -d}, {w, 0, d}, {w, h, d}, {w, h, -d}, div).build());
    s.meshes.push_back(MeshBuilder("short-block", kWhite).box({0.05f, 0, 0.05f}, {0.65f, 0.6f, 0.65f}, -0.29f, false).build());
    s.meshes.push_back(MeshBuilder("tall-block", kWhite).box({-0.7f, 0, -0.6f}, {-0.1f, 1.2f, 0.0f}, 0.29f, false).build());
    const float lamp = 0.25f, y = h - 0.005f;
    s.meshes.push_back(MeshBuilder("lamp", kLamp).quad({-lamp, y, lamp}, {lamp, y, lamp}, {lamp, y, -lamp}, {-lamp, y, -lamp}).build());
    // The panel faces down: flip its winding and normal.
    for (std::size_t t = 0; t + 2 < s.meshes.back().indices.size(); t += 3)
        std::swap(s.meshes.back().indices[t + 1], s.meshes.back().indices[t + 2]);
    for (glm::vec3& n : s.meshes.back().normals) n = -n;

    Light lamp_light;
    lamp_light.name = "lamp";
    lamp_light.type = LightType::Spot;
    lamp_light.position = {0.0f, h - 0.02f, 0.0f};
    lamp_light.direction = {0.0f, -1.0f, 0.0f};
    lamp_light.color = {1.0f, 0.85f, 0.6f};
    lamp_light.intensity = 6.0f;  // candela
    lamp_light.inner_cone = glm::radians(20.0f);
    lamp_light.outer_cone = glm::radians(80.0f);
    s.lights.push_back(lamp_light);

    Camera cam;
    cam.name = "front";
    cam.position = {0.0f, 1.0f, 3.9f};
    cam.forward = {0.0f, 0.0f, -1.0f};
    cam.up = {0.0f, 1.0f, 0.0f};
    cam.yfov = glm::radians(39.3f);
    cam.znear = 0.05f;
    cam.zfar = 20.0f;
    s.cameras.push_back(cam);
    return s;
}

// The Cornell box with glossy surfaces, for the specular part (issue 14's
// test scene): a polished white floor (dielectric, roughness 0.2) and a
// brushed metal tall block (silver-like, metallic, roughness 0.35); the rest
// as in builtin:cornell.
Scene make_cornell_glossy() {
    Scene s = make_cornell();
    s.source = "builtin:cornell-glossy";
    Material floor = diffuse("polished-floor", {0.73f, 0.73f, 0.73f});
    floor.roughness = 0.2f;
    Material metal = diffuse("metal", {0.91f, 0.92f, 0.92f});
    metal.metallic = 1.0f;
    metal.roughness = 0.35f;
    const int floor_index = static_cast<int>(s.materials.size());
    s.materials.push_back(floor);
    s.materials.push_back(metal);
    for (Mesh& m : s.meshes) {
        if (m.name == "floor") m.material = floor_index;
        if (m.name == "tall-block") m.material = floor_index + 1;
    }
    return s;
}

}  // namespace

std::vector<std::string> builtin_scene_names() { return {"cornell", "cornell-glossy"}; }

Scene make_builtin_scene(std::string_view name) {
    if (name == "cornell") return make_cornell();
    if (name == "cornell-glossy") return make_cornell_glossy();
    std::string known;
    for (const std::string& n : builtin_scene_names()) known += " builtin:" + n;
    throw SceneError(cat("builtin:", name, ": no such built-in scene (known:", known, ")"));
}

}  // namespace lc
