// The progressive refinement's CPU engine: worker threads that trace paths
// with the Embree tracer (gi/reference_tracer.h, TexelPathSampler) in the
// background, visible texels first, then fresh ones, then the rest, one path
// per open texel per sweep, until every texel meets the refiner's stop rule.
// The GL side copies the sums out (snapshot) and publishes them exactly as
// the GPU engine's (gi/lightmap_refiner.h). For machines whose GL is a
// software rasterizer, where Embree traces many times faster than compute shaders.
#pragma once

#include "engine/scene.h"
#include "gi/reference_tracer.h"

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace lc {

struct CpuRefineRule {
    double target_rel_se = 0.03;
    double floor = 0.0;            // luminance floor of the relative SE
    int min_paths = 16;
    int max_paths = 1 << 16;
};

// The stop rule of shaders/gi/refine_state.glsl, on the CPU (the worker, the
// refiner's summary).
bool refine_texel_closed(const TexelPathSampler::Sums& sums, const CpuRefineRule& rule);

class CpuRefineWorker {
public:
    // `threads` at normal priority, then `spare_threads` at the lowest (SCHED_IDLE), which
    // trace only on time the rest of the process (and the GL driver) leaves idle.
    CpuRefineWorker(const Scene& scene, int resolution, int threads, int spare_threads = 0, int max_bounces = 16,
                    int roulette_from = 3, std::uint64_t seed = 1);
    ~CpuRefineWorker();
    CpuRefineWorker(const CpuRefineWorker&) = delete;
    CpuRefineWorker& operator=(const CpuRefineWorker&) = delete;

    std::size_t texel_count() const { return sums_.size(); }

    // Forget every estimate and start again with these punctual lights (a light change).
    void reset(const std::vector<Light>& lights);
    void set_rule(const CpuRefineRule& rule);
    // Paused workers trace nothing (each finishes the chunk it holds); for
    // benchmarks that must not count their own measuring time as tracing time.
    void set_paused(bool paused);
    // Per texel index, 1 = visible (traced first from the next sweep on).
    void set_visible(std::vector<std::uint8_t> visible);
    // Copies the sums out as the GPU layout: RGB sum + paths; sum Y, sum Y^2, back, dropped;
    // the directional moment (Sums::y_dir) + Sums::y_dir_norm2. Returns false (and copies nothing) when
    // nothing changed since the last call.
    bool snapshot(std::vector<float>& sums, std::vector<float>& moments, std::vector<float>& directions);
    bool converged() const { return converged_.load(); }
    std::uint64_t paths() const { return paths_.load(); }   // since the last reset
    std::size_t open_texels() const { return open_.load(); }
    std::size_t visible_open_texels() const { return visible_open_.load(); }
    int threads() const { return int(workers_.size()) - spare_threads_; }
    int spare_threads() const { return spare_threads_; }

private:
    void run(bool spare);
    std::vector<std::uint32_t> open_list();   // under mutex_

    std::shared_ptr<const TexelPathSampler> tracer_;   // workers hold a copy while they trace
    std::mutex mutex_;
    std::condition_variable wake_;
    std::vector<TexelPathSampler::Sums> sums_;
    std::vector<std::uint8_t> visible_;
    CpuRefineRule rule_;
    std::vector<std::uint32_t> sweep_;   // the texels of the current sweep
    std::size_t next_ = 0;               // next entry of sweep_ to hand out
    std::uint64_t generation_ = 0;       // bumped by reset()
    bool changed_ = false, stop_ = false, paused_ = false;
    std::atomic<bool> converged_{false};
    std::atomic<std::uint64_t> paths_{0};
    std::atomic<std::size_t> open_{0}, visible_open_{0};
    int spare_threads_ = 0;
    std::vector<std::thread> workers_;
};

}  // namespace lc
