// Bake and export: the whole lightmap of the current session (every valid
// texel, the "scene load" strategy) with the studio's current lights, written
// as DIR/lightmap.exr (linear float RGBA), DIR/lightmap.png (display-encoded)
// and DIR/scene.gltf (the atlased scene with TEXCOORD_1), ready to use as a
// static lightmap in three.js or Babylon.js (docs/studio.md).
#pragma once

#include "apps/studio/studio_session.h"

#include <filesystem>
#include <string>

namespace lc {

struct ExportResult {
    std::filesystem::path dir;
    int lightmap = 0;
    std::size_t valid_texels = 0;
    std::size_t nan_texels = 0;
    double seconds = 0.0;
    std::string summary() const;   // one line for the log and the panel
};

// `eye`: the view the specular part (A) is computed for. Throws
// std::runtime_error naming a file it cannot write.
ExportResult bake_and_export(const StudioSession& session, const glm::vec3& eye, const std::filesystem::path& dir);

}  // namespace lc
