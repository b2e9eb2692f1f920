#include "engine/gltf_writer.h"

#include "engine/atomic_file.h"
#include "engine/image_io.h"
#include "engine/log.h"

#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include <cstring>
#include <fstream>
#include <stdexcept>

namespace lc {
namespace {

using json = nlohmann::json;

constexpr int kFloat = 5126, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

class BinaryBuilder {
public:
    // Appends data as one buffer view plus one accessor; returns the accessor index.
    template <class T>
    int add(json& doc, const std::vector<T>& values, const char* type, int component_type, int target,
            bool with_bounds = false) {
        while (bytes_.size() % 4) bytes_.push_back(0);
        const std::size_t offset = bytes_.size();
        const std::size_t size = values.size() * sizeof(T);
        bytes_.resize(offset + size);
        if (size) std::memcpy(bytes_.data() + offset, values.data(), size);
        doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}, {"target", target}});
        json acc = {{"bufferView", doc["bufferViews"].size() - 1}, {"componentType", component_type},
                    {"count", values.size()}, {"type", type}};
        if constexpr (std::is_same_v<T, glm::vec3>) {
            if (with_bounds && !values.empty()) {
                glm::vec3 lo(values[0]), hi(values[0]);
                for (const glm::vec3& v : values) { lo = glm::min(lo, v); hi = glm::max(hi, v); }
                acc["min"] = {lo.x, lo.y, lo.z};
                acc["max"] = {hi.x, hi.y, hi.z};
            }
        }
        doc["accessors"].push_back(acc);
        return static_cast<int>(doc["accessors"].size() - 1);
    }
    const std::vector<char>& bytes() const { return bytes_; }

private:
    std::vector<char> bytes_;
};

json vec(const glm::vec3& v) { return {v.x, v.y, v.z}; }

// Node rotation turning glTF's -z (lights, cameras) onto `forward`, with `up`.
json rotation_towards(const glm::vec3& forward, const glm::vec3& up_hint) {
    glm::vec3 f = glm::normalize(forward);
    glm::vec3 up = std::abs(glm::dot(f, up_hint)) > 0.999f ? glm::vec3(1, 0, 0) : up_hint;
    glm::vec3 right = glm::normalize(glm::cross(f, up));
    up = glm::cross(right, f);
    glm::quat q = glm::quat_cast(glm::mat3(right, up, -f));
    return {q.x, q.y, q.z, q.w};
}

}  // namespace

void write_gltf(const Scene& scene, const std::filesystem::path& gltf_path) {
    const std::filesystem::path bin_path = std::filesystem::path(gltf_path).replace_extension(".bin");
    const std::string stem = gltf_path.stem().string();
    json doc;
    doc["asset"] = {{"version", "2.0"}, {"generator", "lightcast"}};
    doc["scene"] = 0;
    doc["scenes"] = json::array({{{"nodes", json::array()}}});
    json& roots = doc["scenes"][0]["nodes"];
    BinaryBuilder bin;

    // Images and textures.
    std::vector<int> texture_of_image(scene.images.size(), -1);
    for (std::size_t i = 0; i < scene.images.size(); ++i) {
        const Image& img = scene.images[i];
        if (img.rgba.empty()) continue;
        const std::string name = cat(stem, "_image", i, ".png");
        write_png(gltf_path.parent_path() / name, ByteImage{img.width, img.height, img.rgba});
        doc["images"].push_back({{"uri", name}, {"name", img.name}});
        doc["textures"].push_back({{"source", doc["images"].size() - 1}});
        texture_of_image[i] = static_cast<int>(doc["textures"].size() - 1);
    }
    bool uses_emissive_strength = false;
    for (const Material& m : scene.materials) {
        json pbr = {{"baseColorFactor", {m.base_color.r, m.base_color.g, m.base_color.b, m.base_color.a}},
                    {"metallicFactor", m.metallic}, {"roughnessFactor", m.roughness}};
        if (m.base_color_image >= 0 && texture_of_image[m.base_color_image] >= 0)
            pbr["baseColorTexture"] = {{"index", texture_of_image[m.base_color_image]}};
        json mat = {{"name", m.name}, {"pbrMetallicRoughness", pbr}, {"emissiveFactor", vec(m.emissive)},
                    {"doubleSided", m.double_sided}};
        if (m.alpha_mode == AlphaMode::Mask) { mat["alphaMode"] = "MASK"; mat["alphaCutoff"] = m.alpha_cutoff; }
        if (m.alpha_mode == AlphaMode::Blend) mat["alphaMode"] = "BLEND";
        if (m.emissive_strength != 1.0f) {
            mat["extensions"]["KHR_materials_emissive_strength"] = {{"emissiveStrength", m.emissive_strength}};
            uses_emissive_strength = true;
        }
        doc["materials"].push_back(mat);
    }

    // One mesh and one node per scene mesh: geometry is already in world space.
    for (const Mesh& m : scene.meshes) {
        json attributes;
        attributes["POSITION"] = bin.add(doc, m.positions, "VEC3", kFloat, kArrayBuffer, true);
        attributes["NORMAL"] = bin.add(doc, m.normals, "VEC3", kFloat, kArrayBuffer);
        if (!m.uv0.empty()) attributes["TEXCOORD_0"] = bin.add(doc, m.uv0, "VEC2", kFloat, kArrayBuffer);
        if (!m.uv1.empty()) attributes["TEXCOORD_1"] = bin.add(doc, m.uv1, "VEC2", kFloat, kArrayBuffer);
        const int indices = bin.add(doc, m.indices, "SCALAR", kUnsignedInt, kElementArrayBuffer);
        doc["meshes"].push_back({{"name", m.name},
                                 {"primitives", json::array({{{"attributes", attributes},
                                                              {"indices", indices},
                                                              {"material", m.material}}})}});
        doc["nodes"].push_back({{"name", m.name}, {"mesh", doc["meshes"].size() - 1}});
        roots.push_back(doc["nodes"].size() - 1);
    }
    for (const Light& l : scene.lights) {
        json light = {{"name", l.name}, {"color", vec(l.color)}, {"intensity", l.intensity}};
        light["type"] = l.type == LightType::Directional ? "directional" : l.type == LightType::Point ? "point" : "spot";
        if (l.range > 0.0f) light["range"] = l.range;
        if (l.type == LightType::Spot) light["spot"] = {{"innerConeAngle", l.inner_cone}, {"outerConeAngle", l.outer_cone}};
        doc["extensions"]["KHR_lights_punctual"]["lights"].push_back(light);
        const int index = static_cast<int>(doc["extensions"]["KHR_lights_punctual"]["lights"].size() - 1);
        doc["nodes"].push_back({{"name", l.name}, {"translation", vec(l.position)},
                                {"rotation", rotation_towards(l.direction, {0, 1, 0})},
                                {"extensions", {{"KHR_lights_punctual", {{"light", index}}}}}});
        roots.push_back(doc["nodes"].size() - 1);
    }
    for (const Camera& c : scene.cameras) {
        json persp = {{"yfov", c.yfov}, {"znear", c.znear}};
        if (c.zfar > c.znear) persp["zfar"] = c.zfar;
        doc["cameras"].push_back({{"name", c.name}, {"type", "perspective"}, {"perspective", persp}});
        doc["nodes"].push_back({{"name", c.name}, {"camera", doc["cameras"].size() - 1},
                                {"translation", vec(c.position)}, {"rotation", rotation_towards(c.forward, c.up)}});
        roots.push_back(doc["nodes"].size() - 1);
    }
    std::vector<std::string> used;
    if (!scene.lights.empty()) used.push_back("KHR_lights_punctual");
    if (uses_emissive_strength) used.push_back("KHR_materials_emissive_strength");
    if (!used.empty()) doc["extensionsUsed"] = used;

    doc["buffers"] = json::array({{{"uri", bin_path.filename().string()}, {"byteLength", bin.bytes().size()}}});
    // The buffer first: a .gltf on disk always has its .bin.
    write_bytes_atomically(bin_path, bin.bytes());
    const std::string text = doc.dump(1) + '\n';
    write_bytes_atomically(gltf_path, text);
}

}  // namespace lc
