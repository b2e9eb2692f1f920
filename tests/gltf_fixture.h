// Writes small glTF files for loader tests: a JSON document built in the test
// plus one binary buffer, so each test can break exactly one thing.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace lc::test {

using json = nlohmann::json;

class GltfFixture {
public:
    GltfFixture() {
        doc["asset"] = {{"version", "2.0"}};
        doc["scene"] = 0;
        doc["scenes"] = json::array({{{"nodes", json::array()}}});
    }

    // Appends raw values to the buffer with a view and an accessor; returns the accessor index.
    template <class T>
    int accessor(const std::vector<T>& values, const std::string& type, int component_type, int count) {
        while (bin.size() % 4) bin.push_back(0);
        const std::size_t offset = bin.size();
        bin.resize(offset + values.size() * sizeof(T));
        std::memcpy(bin.data() + offset, values.data(), values.size() * sizeof(T));
        doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * sizeof(T)}});
        doc["accessors"].push_back({{"bufferView", doc["bufferViews"].size() - 1}, {"componentType", component_type},
                                    {"count", count}, {"type", type}});
        return static_cast<int>(doc["accessors"].size() - 1);
    }
    int positions(const std::vector<float>& xyz) { return accessor(xyz, "VEC3", 5126, static_cast<int>(xyz.size() / 3)); }

    // A mesh with one triangle primitive; returns the node index (added to the scene).
    int add_mesh_node(int position_accessor, int index_accessor = -1, json node_extra = json::object()) {
        json prim = {{"attributes", {{"POSITION", position_accessor}}}};
        if (index_accessor >= 0) prim["indices"] = index_accessor;
        doc["meshes"].push_back({{"primitives", json::array({prim})}});
        json node = {{"mesh", doc["meshes"].size() - 1}};
        node.update(node_extra);
        doc["nodes"].push_back(node);
        const int index = static_cast<int>(doc["nodes"].size() - 1);
        doc["scenes"][0]["nodes"].push_back(index);
        return index;
    }

    // The unit right triangle in the z = 0 plane, non-indexed.
    int add_triangle(json node_extra = json::object()) {
        return add_mesh_node(positions({0, 0, 0, 1, 0, 0, 0, 1, 0}), -1, std::move(node_extra));
    }

    // Writes name.gltf and name.bin (external buffer) into dir.
    std::filesystem::path write(const std::filesystem::path& dir, const std::string& name = "scene") {
        std::ofstream(dir / (name + ".bin"), std::ios::binary).write(bin.data(), static_cast<std::streamsize>(bin.size()));
        json d = doc;
        if (!bin.empty()) d["buffers"] = json::array({{{"uri", name + ".bin"}, {"byteLength", bin.size()}}});
        const auto path = dir / (name + ".gltf");
        std::ofstream(path) << d.dump(1);
        return path;
    }

    // Writes a .glb with the buffer in the BIN chunk.
    std::filesystem::path write_glb(const std::filesystem::path& dir, const std::string& name = "scene") {
        json d = doc;
        std::vector<char> b = bin;
        while (b.size() % 4) b.push_back(0);
        d["buffers"] = json::array({{{"byteLength", bin.size()}}});
        std::string text = d.dump();
        while (text.size() % 4) text.push_back(' ');
        const auto path = dir / (name + ".glb");
        std::ofstream out(path, std::ios::binary);
        auto u32 = [&](std::uint32_t v) { out.write(reinterpret_cast<const char*>(&v), 4); };
        out.write("glTF", 4);
        u32(2);
        u32(static_cast<std::uint32_t>(12 + 8 + text.size() + 8 + b.size()));
        u32(static_cast<std::uint32_t>(text.size()));
        u32(0x4E4F534A);  // JSON
        out.write(text.data(), static_cast<std::streamsize>(text.size()));
        u32(static_cast<std::uint32_t>(b.size()));
        u32(0x004E4942);  // BIN
        out.write(b.data(), static_cast<std::streamsize>(b.size()));
        return path;
    }

    json doc;
    std::vector<char> bin;
};

}  // namespace lc::test
