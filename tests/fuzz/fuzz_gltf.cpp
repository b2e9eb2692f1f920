// The glTF loader (engine/gltf_loader.cpp: tinygltf, then our validation),
// .gltf text and .glb alike: any input gives a scene or a SceneError, and a
// scene it returns holds only finite vertices and in-range indices.
#include "engine/scene_loader.h"
#include "tests/fuzz/fuzz_check.h"

#include <cmath>
#include <cstdint>
#include <span>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // External URIs resolve against a folder that does not exist: the fuzzer
    // must not read the machine's files.
    try {
        const lc::Scene scene = lc::load_gltf_from_memory(std::span(data, size), "fuzz.gltf", "/nonexistent-lightcast-fuzz");
        LC_FUZZ_CHECK(!scene.materials.empty(), "a scene has a material");
        for (const lc::Mesh& mesh : scene.meshes) {
            for (const auto& p : mesh.positions)
                LC_FUZZ_CHECK(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z), "positions are finite");
            LC_FUZZ_CHECK(mesh.normals.size() == mesh.positions.size(), "a normal per vertex");
            LC_FUZZ_CHECK(mesh.uv0.empty() || mesh.uv0.size() == mesh.positions.size(), "a uv per vertex or none");
            for (std::uint32_t index : mesh.indices) LC_FUZZ_CHECK(index < mesh.positions.size(), "indices in range");
            LC_FUZZ_CHECK(mesh.indices.size() % 3 == 0, "whole triangles");
            LC_FUZZ_CHECK(mesh.material >= 0 && mesh.material < static_cast<int>(scene.materials.size()),
                          "material index in range");
        }
    } catch (const lc::SceneError&) {
    }
    return 0;
}
