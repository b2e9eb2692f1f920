#include "apps/studio/studio_export.h"

#include "engine/gltf_writer.h"
#include "engine/image_io.h"
#include "engine/light_set.h"
#include "engine/log.h"
#include "gi/lightmap_baker.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <vector>

namespace lc {

std::string ExportResult::summary() const {
    return cat("exported ", (dir / "lightmap.exr").string(), ", lightmap.png, scene.gltf (", lightmap, "x", lightmap,
               ", ", valid_texels, " valid texels, ", nan_texels, " NaN texels, ", static_cast<int>(seconds * 1000.0),
               " ms)");
}

ExportResult bake_and_export(const StudioSession& session, const glm::vec3& eye, const std::filesystem::path& dir) {
    const auto start = std::chrono::steady_clock::now();
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error(cat(dir.string(), ": cannot create the folder (", ec.message(), ")"));

    // A bake of its own, so the live session's state (fill progress, the
    // viewer's specular part) is left as it is.
    const GpuScene& gpu = session.server().gpu_scene();
    LightSet lights;
    lights.update(gpu, session.lights());
    BakeOptions options = session.settings().bake;
    options.camera_position = eye;
    LightmapBaker baker(gpu, lights, options);
    const BakeStats stats = baker.bake();
    const FloatImage lightmap = baker.read_lightmap();

    // Everything goes to a staging folder first and is moved in only when all
    // of it was written: a full disk leaves the previous export as it was.
    Scene scene = session.scene();
    scene.lights = session.lights();
    const std::filesystem::path stage = dir / cat(".export-", ::getpid());
    try {
        std::filesystem::remove_all(stage);
        std::filesystem::create_directories(stage);
        write_image(stage / "lightmap.exr", lightmap);
        write_image(stage / "lightmap.png", lightmap);
        write_gltf(scene, stage / "scene.gltf");
        std::vector<std::filesystem::path> files;
        for (const auto& entry : std::filesystem::directory_iterator(stage)) files.push_back(entry.path());
        // The .gltf last: whoever reads it finds its buffer and textures.
        std::stable_partition(files.begin(), files.end(), [](const auto& p) { return p.extension() != ".gltf"; });
        for (const auto& file : files) std::filesystem::rename(file, dir / file.filename());
        std::filesystem::remove(stage);
    } catch (const std::exception& e) {
        std::error_code ignored;
        std::filesystem::remove_all(stage, ignored);
        throw std::runtime_error(cat("export to ", dir.string(), " failed, nothing was replaced: ", e.what()));
    }

    ExportResult r;
    r.dir = dir;
    r.lightmap = stats.lightmap;
    r.valid_texels = stats.valid_texels;
    r.nan_texels = stats.nan_texels;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
}

}  // namespace lc
