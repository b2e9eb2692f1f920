// Writes a Scene as glTF 2.0: OUT.gltf, OUT.bin beside it, and the base
// colour images as PNG files (OUT_image<N>.png). Every mesh carries its
// lightmap UV as TEXCOORD_1, the attribute three.js and Babylon.js read as
// the lightmap UV; lights go out as KHR_lights_punctual, cameras as nodes.
#pragma once

#include "engine/scene.h"

#include <filesystem>

namespace lc {

// Throws std::runtime_error naming the file it could not write.
void write_gltf(const Scene& scene, const std::filesystem::path& gltf_path);

}  // namespace lc
