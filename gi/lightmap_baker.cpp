#include "gi/lightmap_baker.h"

#include <cmath>
#include <stdexcept>

namespace lc {

LightmapBaker::LightmapBaker(const GpuScene& scene, const LightSet& lights, const BakeOptions& options)
    : scene_(scene),
      lights_(lights),
      options_(options),
      grid_(fit_voxel_grid(scene.scene().bounds(), options.voxels)),
      tsg_(options.lightmap),
      voxelizer_(grid_),
      injection_(grid_),
      tracer_(options.lightmap, grid_),
      bounce_(grid_),
      dilation_(options.lightmap),
      lightmap_(Texture::create(GL_TEXTURE_2D)) {
    if (options.bounces < 1 || options.bounces > 16) throw std::invalid_argument("bounces must be in [1, 16]");
    glTextureStorage2D(lightmap_.id(), 1, GL_RGBA16F, options.lightmap, options.lightmap);
    glTextureParameteri(lightmap_.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(lightmap_.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(lightmap_.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(lightmap_.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

BakeStats LightmapBaker::bake(const std::function<void(const std::string&, float)>& progress) {
    StageTimer timer;
    const int steps = 6 + 3 * (options_.bounces - 1);
    int done = 0;
    auto report = [&](const char* stage) {
        if (progress) progress(stage, float(done) / steps);
        ++done;
    };
    const float zero[4] = {0, 0, 0, 0};
    glClearTexImage(lightmap_.id(), 0, GL_RGBA, GL_FLOAT, zero);

    report("tsg");
    tsg_.run(scene_, &timer);
    report("voxelize");
    voxelizer_.run(scene_, &timer);
    report("inject");
    injection_.run(voxelizer_, lights_, 0, &timer);
    tracer_.list_valid_texels(tsg_, &timer);
    report("diffuse");
    tracer_.run(tsg_, injection_.radiance(), lightmap_.id(), kDiffuse, options_.camera_position, options_.cones,
                &timer, "diffuse");
    for (int b = 1; b < options_.bounces; ++b) {
        report("bounce");
        bounce_.run(tsg_, tracer_, lightmap_.id(), &timer);
        report("inject");
        injection_.run(voxelizer_, lights_, bounce_.bounce_volume(), &timer);
        report("diffuse");
        tracer_.run(tsg_, injection_.radiance(), lightmap_.id(), kDiffuse, options_.camera_position, options_.cones,
                    &timer, "diffuse");
    }
    report("specular");
    tracer_.run(tsg_, injection_.radiance(), lightmap_.id(), kSpecular, options_.camera_position, options_.cones,
                &timer, "specular");
    report("dilate");
    dilation_.run(tsg_, tracer_.buried(), lightmap_.id(), options_.dilate, &timer);
    if (progress) progress("done", 1.0f);

    BakeStats stats;
    stats.lightmap = options_.lightmap;
    stats.valid_texels = tracer_.listed_texels();
    stats.voxel_resolution = grid_.resolution;
    stats.filled_voxels = voxelizer_.count_filled();
    stats.bounces = options_.bounces;
    const FloatImage lm = read_lightmap();
    for (float v : lm.rgba) stats.nan_texels += !std::isfinite(v);
    stats.stages = timer.totals();
    return stats;
}

FloatImage LightmapBaker::read_lightmap() const {
    FloatImage img;
    img.width = img.height = options_.lightmap;
    img.rgba.resize(static_cast<std::size_t>(img.width) * img.height * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(lightmap_.id(), 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(img.rgba.size() * sizeof(float)),
                      img.rgba.data());
    return img;
}

}  // namespace lc
