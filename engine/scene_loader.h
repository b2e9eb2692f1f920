// Loads a scene named as on every command: a glTF 2.0 file (.gltf with
// external or embedded buffers, or .glb) or "builtin:NAME".
//
// Bad input gets one SceneError whose message names the file and the offending
// element ("scene.gltf: accessor 3: ..."). Where skipping is sound (a
// degenerate or non-finite triangle, a missing texture, a non-triangle
// primitive) the loader skips, and records a warning instead.
#pragma once

#include "engine/scene.h"

#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace lc {

class SceneError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct LoadReport {
    std::vector<std::string> warnings;   // already prefixed with the file name
    std::size_t dropped_triangles = 0;   // degenerate or non-finite
};

Scene load_gltf(const std::filesystem::path& path, LoadReport* report = nullptr);
// The same from bytes in memory (the fuzz target): `name` stands for the file
// in messages, external URIs resolve against `base_dir`.
Scene load_gltf_from_memory(std::span<const std::uint8_t> bytes, const std::filesystem::path& name,
                            const std::filesystem::path& base_dir, LoadReport* report = nullptr);

// "builtin:NAME" or a glTF path. Warnings go to the log as well as the report.
Scene load_scene(std::string_view spec, LoadReport* report = nullptr);

// Names accepted after "builtin:".
std::vector<std::string> builtin_scene_names();
Scene make_builtin_scene(std::string_view name);   // throws SceneError if unknown

}  // namespace lc
