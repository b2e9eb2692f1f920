// Progressive refinement: the cone-traced lightmap is the answer of the
// frame after a change; this then spends a time budget per frame on GPU path
// tracing (gi/gpu_path_tracer.h) of the texels that are not converged yet,
// visible ones first (the last VRLM marking), then fresh ones, then the rest,
// and publishes the combination of both estimates by inverse variance. Each
// texel stops at its target standard error, so a converged lightmap costs
// nothing per frame; a light change resets every estimate (the cone tracer's
// new answer shows at once, the path tracer's takes over as it firms up).
#pragma once

#include "engine/gl_objects.h"
#include "engine/image_io.h"
#include "engine/light_set.h"
#include "engine/scene.h"
#include "engine/shader.h"
#include "engine/stage_timer.h"
#include "gi/cpu_refine_worker.h"
#include "gi/dilation.h"
#include "gi/gpu_path_tracer.h"
#include "gi/texel_gbuffer.h"

#include <array>
#include <chrono>
#include <memory>

namespace lc {

// Who traces the paths: compute shaders (gi/gpu_path_tracer.h), or Embree on
// CPU threads in the background (gi/cpu_refine_worker.h); auto picks the CPU
// when the GL is a software rasterizer (llvmpipe), where it is far faster.
enum class RefineEngine { Auto, Gpu, Cpu };
const char* to_string(RefineEngine e);

struct RefineOptions {
    RefineEngine engine = RefineEngine::Auto;
    int cpu_threads = 0;           // CPU engine: worker threads (0 = all cores but one, plus one at the lowest priority)
    double target_rel_se = 0.03;   // a texel stops when SE <= this x max(its luminance, floor)
    double floor_fraction = 0.01;  // the floor: this fraction of the lightmap's mean luminance
    int min_paths = 16;            // paths before a texel may stop (its SE needs a few)
    int max_paths = 1 << 16;       // paths per texel at most
    int max_paths_per_frame = 16;  // per texel and frame, when the budget covers every open texel more than once
    // The blend: the cone tracer's answer counts as this many paths
    // (shaders/refine_resolve.comp) until it is measured, then its measured
    // squared error over the per-path variance, every estimate_interval_s.
    double vct_paths = 16.0;
    // The same for directional specular's gradient u (shaders/refine_direction.comp): how many
    // paths the cone tracer's u is worth until measured (its squared error against the paths'
    // fit over the fit's per-path variance; 52 measured on builtin:cornell 256², docs/refinement.md).
    double vct_direction_paths = 50.0;
    double estimate_interval_s = 2.0;
    bool blend = true;             // false: publish the path-traced mean alone (diagnostics)
    // An open texel pools the paths of neighbours within this many texels on
    // the same surface whose means agree with its own (shaders/refine_resolve.comp); 0 = off.
    int filter_radius = 2;
    // The agreement: a neighbour differing by this many combined standard errors counts
    // e^-1/2. Measured (docs/refinement.md): 2 pooled more on smooth scenes but biased detailed ones.
    double filter_sigmas = 1.0;
    int dilate = 4;                // dilation steps of the published lightmap
    PathTracerOptions tracer;
};

// The stream's 8-bit code curve (streaming/lightmap_codec.h's ToneCurve):
// a texel is republished only when a channel moves by `codes` codes.
struct ChangeThreshold {
    float exposure = 1.0f, white = 64.0f;
    float codes = 0.0f;            // 0: every change is published
};

// The refinement's state over all texels (a readback; the studio's plot).
struct RefineSummary {
    std::size_t texels = 0, open = 0, buried = 0;
    double mean_paths = 0.0;
    double mean_relative_se = 0.0;   // of the path-traced luminance, over texels with >= 2 paths
    // Expected relative RMS error of the published lightmap: per texel the
    // cone tracer's share (1 - w) of its measured error and the paths' share w
    // of their SE (w = n / (n + vct paths)), over the mean luminance.
    double expected_relative_error = 0.0;
};

struct RefineStats {
    std::size_t paths = 0;         // traced this call
    std::size_t open = 0, visible_open = 0, closed = 0;
    double ms = 0.0;               // wall time of the call
    bool converged = false;        // nothing left to trace until the next reset
};

class LightmapRefiner {
public:
    // `scene` must be atlased for `resolution`; needs a current GL context.
    LightmapRefiner(const Scene& scene, int resolution, const RefineOptions& options = {});

    // Forget every estimate (the lights changed; `lights` is current): the next
    // resolve publishes the cone tracer's lightmap.
    void reset(const LightSet& lights);
    // Traces for about `budget_ms` of wall time. `visible` (R8UI markmap, 0 = none) is copied as
    // the visible set when `visible_fresh`; `lights` must be current.
    RefineStats refine(const LightSet& lights, double budget_ms, GLuint visible = 0, bool visible_fresh = false,
                       StageTimer* timer = nullptr);
    // The same for a count of texel-paths instead of a time (tests): at most one
    // path per texel per dispatch, visible texels first.
    RefineStats refine_paths(const LightSet& lights, std::size_t paths, GLuint visible = 0, bool visible_fresh = false,
                             StageTimer* timer = nullptr);
    // Publishes into output(): the blend of `vct` (RGBA16F lightmap, cone-traced) and the
    // path-traced estimates, then dilation. With `vct_direction` (directional specular: the
    // cone tracer's gradient texture, LightmapBaker::direction()) also direction_output():
    // converged texels the gradient of their paths, the others the cone tracer's.
    // Returns the texels written (either texture).
    std::size_t resolve(const TexelGBuffer& tsg, GLuint vct, GLuint buried, const ChangeThreshold& change,
                        StageTimer* timer = nullptr, GLuint vct_direction = 0);

    GLuint output() const { return output_.id(); }   // RGBA16F, lightmap-sized
    // RGBA16F, xyz = u; 0 until a resolve with a direction texture.
    GLuint direction_output() const { return direction_output_ ? direction_output_.id() : 0; }
    const GpuPathTracer& tracer() const { return tracer_; }   // the per-texel sums live in its buffers either way
    GpuPathTracer& tracer_for_tests() { return tracer_; }
    RefineEngine engine() const { return engine_; }           // Gpu or Cpu (never Auto)
    int cpu_threads() const { return cpu_ ? cpu_->threads() : 0; }          // at normal priority
    int cpu_spare_threads() const { return cpu_ ? cpu_->spare_threads() : 0; }   // at the lowest
    const RefineOptions& options() const { return options_; }
    bool converged() const { return converged_; }
    double vct_paths() const { return vct_paths_; }   // the blend's current figure
    double vct_direction_paths() const { return vct_direction_paths_; }   // the same for u
    double vct_direction_error() const { return vct_direction_error_; }   // measured RMS |u_vct - u_paths| (0: not yet)
    double vct_rel_error() const { return vct_rel_error_; }   // measured RMS error of the VCT / mean (0: not yet)
    double ms_per_path() const { return ms_per_path_; }        // measured cost (wall ms per texel-path)
    std::uint64_t paths_since_reset() const { return paths_since_reset_; }
    RefineSummary summarize() const;   // reads back every texel's sums
    void pause_background(bool paused) { if (cpu_) cpu_->set_paused(paused); }   // the CPU engine's workers (benchmarks)
    double luminance_floor() const { return floor_; }
    std::uint64_t max_paths_per_texel() const { return std::uint64_t(options_.max_paths); }

private:
    void measure_vct_error(GLuint vct, GLuint vct_direction);
    void measure_vct_direction_error(const std::vector<TexelEstimate>& est, GLuint vct_direction);
    RefineStats refine_on_cpu(GLuint visible, bool visible_fresh);
    void count_cpu_texels(RefineStats& stats) const;   // open / visible open / closed, from the worker
    void pool(const TexelGBuffer& tsg, StageTimer* timer);   // shaders/refine_pool.comp, when the sums changed
    void set_state_uniforms(const Program& program) const;   // shaders/gi/refine_state.glsl
    CpuRefineRule stop_rule() const { return {options_.target_rel_se, floor_, options_.min_paths, options_.max_paths}; }
    std::array<std::uint32_t, 4> list_open(GLuint visible, bool visible_fresh, StageTimer* timer);

    int resolution_;
    RefineOptions options_;
    GpuPathTracer tracer_;
    RefineEngine engine_ = RefineEngine::Gpu;
    std::unique_ptr<CpuRefineWorker> cpu_;
    std::uint64_t cpu_paths_seen_ = 0;
    std::vector<float> cpu_sums_, cpu_moments_, cpu_directions_;
    void resolve_direction(const TexelGBuffer& tsg, GLuint vct_direction, const ChangeThreshold& change);
    Program list_program_, pool_program_, resolve_program_, direction_program_;
    Buffer work_, counts_, changed_, pooled_;   // pooled_: vec4 per texel, RGB sum + weighted paths
    Buffer pooled_directions_;                  // vec4 per texel: directional moment + luminance sum, pooled alike
    Buffer direction_changed_;                  // texels refine_direction.comp wrote
    Texture output_, visible_, replace_;   // replace_: R8, the texels dilation fills
    Texture direction_output_;             // made by the first directional resolve
    Dilation dilation_;
    bool have_visible_ = false, converged_ = false, truncation_reported_ = false;
    bool sums_changed_ = true;   // since the last pooling
    double floor_ = 0.0;
    double vct_paths_, vct_rel_error_ = 0.0;
    double vct_direction_paths_, vct_direction_error_ = 0.0;
    double ms_per_path_ = 0.0;
    std::uint64_t paths_since_reset_ = 0;
    std::array<std::uint32_t, 3> cursor_{0, 0, 0};
    std::chrono::steady_clock::time_point next_estimate_{};
};

}  // namespace lc
