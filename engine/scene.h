// The in-memory scene every pass works on: world-space triangle meshes (one per
// primitive instance, so instanced or mirrored meshes stay separate for the
// lightmap atlas), PBR metallic-roughness materials, decoded images, punctual
// lights and cameras.
#pragma once

#include <glm/glm.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace lc {

enum class AlphaMode { Opaque, Mask, Blend };

struct Material {
    std::string name;
    glm::vec4 base_color{1.0f};       // linear RGBA factor
    int base_color_image = -1;        // index into Scene::images, -1 = none
    float metallic = 0.0f;
    float roughness = 1.0f;
    glm::vec3 emissive{0.0f};         // linear RGB factor
    float emissive_strength = 1.0f;   // KHR_materials_emissive_strength
    AlphaMode alpha_mode = AlphaMode::Opaque;
    float alpha_cutoff = 0.5f;
    bool double_sided = false;

    // Emitted radiance in W/(sr m^2)-like units: emissive * strength.
    glm::vec3 emission() const { return emissive * emissive_strength; }
};

// An 8-bit RGBA image in sRGB encoding (base colour textures).
struct Image {
    std::string name;
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgba;   // width * height * 4
};

// One primitive instance, already transformed to world space.
// Triangles are indexed; positions/normals/uv arrays have one entry per vertex.
struct Mesh {
    std::string name;                 // "<node name>/<mesh name>#<primitive>"
    int material = 0;                 // index into Scene::materials
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;   // unit length, always present after loading
    std::vector<glm::vec2> uv0;       // empty when the source had none
    std::vector<glm::vec2> uv1;       // lightmap UV in [0,1]^2; empty until atlased
    std::vector<std::uint32_t> indices;  // 3 per triangle

    std::size_t triangle_count() const { return indices.size() / 3; }
};

enum class LightType { Directional, Point, Spot };

// KHR_lights_punctual semantics: intensity is in lux for directional lights and
// in candela for point and spot lights; colour is linear RGB.
struct Light {
    std::string name;
    LightType type = LightType::Point;
    glm::vec3 position{0.0f};
    glm::vec3 direction{0.0f, -1.0f, 0.0f};  // unit, the way the light travels
    glm::vec3 color{1.0f};
    float intensity = 1.0f;
    float range = 0.0f;                      // 0 = infinite
    float inner_cone = 0.0f;                 // radians, spot only
    float outer_cone = 0.7853982f;           // radians, spot only
};

struct Camera {
    std::string name;
    glm::vec3 position{0.0f, 0.0f, 5.0f};
    glm::vec3 forward{0.0f, 0.0f, -1.0f};    // unit
    glm::vec3 up{0.0f, 1.0f, 0.0f};          // unit, orthogonal to forward
    float yfov = 0.8726646f;                 // radians (50 degrees)
    float znear = 0.05f;
    float zfar = 0.0f;                       // 0 = derive from scene bounds
};

struct Bounds {
    glm::vec3 min{0.0f};
    glm::vec3 max{0.0f};
    glm::vec3 center() const { return 0.5f * (min + max); }
    glm::vec3 extent() const { return max - min; }
    float radius() const { return 0.5f * glm::length(max - min); }
};

struct Scene {
    std::string source;               // file path or "builtin:NAME"
    std::vector<Mesh> meshes;
    std::vector<Material> materials;  // never empty after loading
    std::vector<Image> images;
    std::vector<Light> lights;
    std::vector<Camera> cameras;

    std::size_t triangle_count() const;
    Bounds bounds() const;            // over all mesh positions
    bool has_lightmap_uv() const;     // every mesh has uv1
};

}  // namespace lc
