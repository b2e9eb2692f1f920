#include "gi/lightmap_baker.h"

#include "engine/texture_readback.h"

#include <cmath>
#include <stdexcept>

namespace lc {
namespace {

// A lightmap-sized RGBA16F texture, bilinear and clamped (what renderers sample), zeroed.
Texture sampled_lightmap_texture(int size) {
    Texture t = create_texture_2d(GL_RGBA16F, size, size, GL_LINEAR);
    const float zero[4] = {0, 0, 0, 0};
    glClearTexImage(t.id(), 0, GL_RGBA, GL_FLOAT, zero);
    return t;
}

}  // namespace

LightmapBaker::LightmapBaker(const GpuScene& scene, const LightSet& lights, const BakeOptions& options)
    : scene_(scene),
      lights_(lights),
      options_(options),
      grid_(fit_voxel_grid(scene.scene().bounds(), options.voxels)),
      area_lights_(scene.scene(), options.area_lights),
      tsg_(options.lightmap),
      voxelizer_(grid_),
      injection_(grid_),
      tracer_(options.lightmap, grid_),
      bounce_(grid_),
      dilation_(options.lightmap),
      direction_smoothing_(options.lightmap),
      marker_(options.lightmap, options.marker),
      lightmap_(sampled_lightmap_texture(options.lightmap)),
      stale_(Texture::create(GL_TEXTURE_2D)),
      previous_bounce_input_(Texture::create(GL_TEXTURE_2D)) {
    if (options.bounces < 1 || options.bounces > 16) throw std::invalid_argument("bounces must be in [1, 16]");
    glTextureStorage2D(previous_bounce_input_.id(), 1, GL_RGBA16F, options.lightmap, options.lightmap);
    if (options.specular == SpecularMode::Directional) {
        direction_ = sampled_lightmap_texture(options.lightmap);
        traced_direction_ = sampled_lightmap_texture(options.lightmap);
    }
    if (options.direction_smoothing < 0 || options.direction_smoothing > 8)
        throw std::invalid_argument("direction smoothing must be in [0, 8] texels");
    glTextureStorage2D(stale_.id(), 1, GL_R8UI, options.lightmap, options.lightmap);
    const GLuint one = 1;
    glClearTexImage(stale_.id(), 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &one);
}

void LightmapBaker::prepare_geometry(StageTimer* timer) {
    tsg_.run(scene_, timer);
    voxelizer_.run(scene_, timer, area_lights_.analytic_materials());
    area_lights_.update(scene_, timer);
    geometry_ready_ = true;
}

void LightmapBaker::inject(StageTimer* timer) {
    injection_.run(voxelizer_, lights_, &area_lights_, 0, timer);
    bounce_rounds_ = 0;   // the lightmap traced next is the first bounce again
    reflected_sums_.clear();
}

void LightmapBaker::trace_listed(const glm::vec3& camera_position, bool all_texels, bool specular, std::size_t listed,
                                 StageTimer* timer) {
    // Directional specular comes with the diffuse cones; View mode traces A
    // for the eye in a pass of its own.
    const GLuint direction = directional() ? traced_direction_.id() : 0;
    tracer_.run(tsg_, injection_.radiance(), area_lights_, lightmap_.id(), stale_.id(), kDiffuse, camera_position,
                options_.cones, timer, "diffuse", direction);
    // Bounces splat the whole lightmap into the voxels: only when every texel
    // was just traced (a partial list would bounce a partial lightmap).
    for (int b = 1; all_texels && b < options_.bounces; ++b) {
        inject_bounce(timer);
        tracer_.run(tsg_, injection_.radiance(), area_lights_, lightmap_.id(), stale_.id(), kDiffuse, camera_position,
                    options_.cones, timer, "diffuse", direction);
    }
    if (specular && !directional())
        tracer_.run(tsg_, injection_.radiance(), area_lights_, lightmap_.id(), stale_.id(), kSpecular, camera_position,
                    options_.cones, timer, "specular");
    dilation_.run(tsg_, tracer_.buried(), lightmap_.id(), options_.dilate, timer);
    if (direction) {
        // A partial list changed u only around its texels.
        direction_smoothing_.run(tsg_, tracer_.buried(), direction, direction_.id(), options_.direction_smoothing, timer,
                                 all_texels ? 0 : tracer_.texel_list(), listed);
        dilation_.run(tsg_, tracer_.buried(), direction_.id(), options_.dilate, timer, "dilate_direction");
    }
}

BakeStats LightmapBaker::bake(const std::function<void(const std::string&, float)>& progress) {
    StageTimer timer;
    auto report = [&](const char* stage, float done) { if (progress) progress(stage, done); };
    report("geometry", 0.0f);
    prepare_geometry(&timer);
    report("inject", 0.2f);
    inject(&timer);
    FramePlan all;
    all.strategy = Strategy::Full;
    all.trace_all = true;
    tracer_.clear_list();
    marker_.run(scene_, tsg_, all, {}, stale_.id(), tracer_.texel_list(), &timer);
    report("trace", 0.3f);
    trace_listed(options_.camera_position, true, true, 0, &timer);
    report("done", 1.0f);

    BakeStats stats;
    stats.lightmap = options_.lightmap;
    stats.valid_texels = tracer_.listed().texels;
    stats.voxel_resolution = grid_.resolution;
    stats.filled_voxels = voxelizer_.count_filled();
    stats.bounces = options_.bounces;
    const FloatImage lm = read_lightmap();
    for (float v : lm.rgba) stats.nan_texels += !std::isfinite(v);
    stats.stages = timer.totals();
    return stats;
}

FrameStats LightmapBaker::run_frame(const FramePlan& plan, const std::vector<CameraPose>& cameras, bool shared_specular) {
    StageTimer timer;
    FrameStats stats;
    stats.strategy = plan.strategy;
    if (plan.strategy == Strategy::Idle) return stats;   // nothing changed: no GI work at all
    if (plan.strategy == Strategy::Full || !geometry_ready_) prepare_geometry(&timer);
    // A light change injects direct light only, so what it traces at once is
    // the first bounce; the scheduler then feeds the completed lightmap back
    // (bounce_feedback), one bounce per fill of the lightmap.
    const FramePlan& p = plan;
    if (p.reinject) inject(&timer);
    if (p.bounce_feedback) feed_back_bounce(&timer);
    if (p.stale_all) {
        const GLuint one = 1;
        glClearTexImage(stale_.id(), 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &one);
    }
    if (!p.marks_texels()) {
        // Directional specular's camera move once the fill is done: nothing is stale.
        marker_.clear();
        stats.stages = timer.totals();
        return stats;
    }
    tracer_.clear_list();
    marker_.run(scene_, tsg_, p, cameras, stale_.id(), tracer_.texel_list(), &timer);
    const ConeTracer::Counts counts = tracer_.listed();
    stats.marked = counts.texels;
    stats.marked_diffuse = counts.diffuse;
    stats.marked_specular = counts.specular;
    stats.depth_maps = marker_.depth_maps_drawn();
    stats.mark_visited = marker_.texels_visited();
    if (counts.texels > 0) {
        const glm::vec3 eye = cameras.empty() ? options_.camera_position : cameras.front().position;
        trace_listed(eye, p.trace_all, shared_specular, counts.texels, &timer);
    }
    stats.stages = timer.totals();
    return stats;
}

void LightmapBaker::feed_back_bounce(StageTimer* timer) {
    // The splat reads the texel list: list every valid texel first.
    FramePlan all;
    all.strategy = Strategy::Full;
    all.trace_all = true;
    tracer_.clear_list();
    marker_.run(scene_, tsg_, all, {}, stale_.id(), tracer_.texel_list(), timer);
    inject_bounce(timer);
}

void LightmapBaker::inject_bounce(StageTimer* timer) {
    // The lightmap now holds bounces 1..k. The last splat (k = bounces - 1)
    // sends the series' tail too, its ratio measured from the increments of
    // the reflected luminance (bake and server feedback splat the same
    // lightmaps, so they agree).
    ++bounce_rounds_;
    // The ratio needs two increments: nothing to keep below 3 bounces.
    const bool tail_wanted = options_.bounce_tail && options_.bounces >= 3;
    const bool last = bounce_rounds_ >= options_.bounces - 1;
    float tail = 0.0f;
    if (tail_wanted) {
        const double sum = bounce_.reflected_luminance(tsg_, tracer_, lightmap_.id(), timer);
        const std::size_t n = reflected_sums_.size();
        if (last && n >= 1)
            tail = geometric_tail_scale(sum - reflected_sums_[n - 1], reflected_sums_[n - 1] - (n >= 2 ? reflected_sums_[n - 2] : 0.0));
        reflected_sums_.push_back(sum);
    }
    bounce_.run(tsg_, tracer_, voxelizer_, lightmap_.id(), timer, tail > 0.0f ? previous_bounce_input_.id() : 0, tail);
    if (tail_wanted) {   // the next round's L_previous
        const int size = options_.lightmap;
        glCopyImageSubData(lightmap_.id(), GL_TEXTURE_2D, 0, 0, 0, 0, previous_bounce_input_.id(), GL_TEXTURE_2D, 0, 0, 0, 0,
                           size, size, 1);
    }
    // No area lights: the splatted lightmap already holds their direct light
    // at every texel, so the bounce volume reflects it.
    injection_.run(voxelizer_, lights_, nullptr, bounce_.bounce_volume(), timer);
}

std::size_t LightmapBaker::count_stale() const {
    std::vector<std::uint8_t> stale(static_cast<std::size_t>(options_.lightmap) * options_.lightmap);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(stale_.id(), 0, GL_RED_INTEGER, GL_UNSIGNED_BYTE, static_cast<GLsizei>(stale.size()), stale.data());
    const std::vector<float> pos = tsg_.read_position();
    std::size_t n = 0;
    for (std::size_t i = 0; i < stale.size(); ++i) n += stale[i] && pos[i * 4 + 3] > 0.0f;
    return n;
}

void LightmapBaker::trace_specular(GLuint target, const glm::vec3& eye, StageTimer* timer) {
    tracer_.run(tsg_, injection_.radiance(), area_lights_, target, stale_.id(), kSpecular, eye, options_.cones, timer,
                "specular");
    dilation_.run(tsg_, tracer_.buried(), target, options_.dilate, timer);
}

FloatImage LightmapBaker::read_texture(GLuint texture) const {
    return read_texture_rgba(texture, options_.lightmap, options_.lightmap);
}

}  // namespace lc
