#include "apps/studio/studio_export.h"

#include "engine/gltf_writer.h"
#include "engine/image_io.h"
#include "engine/light_set.h"
#include "engine/log.h"
#include "gi/lightmap_baker.h"

#include <chrono>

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

    write_image(dir / "lightmap.exr", lightmap);
    write_image(dir / "lightmap.png", lightmap);
    Scene scene = session.scene();
    scene.lights = session.lights();
    write_gltf(scene, dir / "scene.gltf");

    ExportResult r;
    r.dir = dir;
    r.lightmap = stats.lightmap;
    r.valid_texels = stats.valid_texels;
    r.nan_texels = stats.nan_texels;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
}

}  // namespace lc
