#include "gi/cpu_refine_worker.h"

#include <algorithm>
#include <cmath>

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace lc {
namespace {

constexpr std::size_t kChunk = 32;   // texels handed to a worker at a time

}  // namespace

bool refine_texel_closed(const TexelPathSampler::Sums& s, const CpuRefineRule& r) {
    const double n = s.paths;
    if (n < r.min_paths) return false;
    if ((2.0 * s.back > n + s.dropped && n >= 4.0 * r.min_paths) || n >= r.max_paths) return true;
    const double mean = s.sum_y / n;
    const double var = std::max({0.0, (double(s.sum_y2) - n * mean * mean) / (n - 1.0), r.floor * r.floor});
    return std::sqrt(var / n) <= r.target_rel_se * std::max(mean, r.floor);
}

CpuRefineWorker::CpuRefineWorker(const Scene& scene, int resolution, int threads, int spare_threads, int max_bounces,
                                 int roulette_from, std::uint64_t seed)
    : tracer_(std::make_shared<const TexelPathSampler>(scene, resolution, max_bounces, roulette_from, seed)),
      sums_(tracer_->texel_count()),
      visible_(tracer_->texel_count(), 0),
      spare_threads_(std::max(0, spare_threads)) {
    const int n = std::max(1, threads);
    for (int i = 0; i < n + spare_threads_; ++i) workers_.emplace_back([this, spare = i >= n] { run(spare); });
}

CpuRefineWorker::~CpuRefineWorker() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
}

void CpuRefineWorker::reset(const std::vector<Light>& lights) {
    auto relit = std::make_shared<const TexelPathSampler>(*tracer_, lights);
    {
        std::lock_guard<std::mutex> lock(mutex_);
        ++generation_;
        tracer_ = std::move(relit);
        std::fill(sums_.begin(), sums_.end(), TexelPathSampler::Sums{});
        sweep_.clear();
        next_ = 0;
        changed_ = true;
        converged_ = false;
        paths_ = 0;
    }
    wake_.notify_all();
}

void CpuRefineWorker::set_paused(bool paused) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        paused_ = paused;
    }
    wake_.notify_all();
}

void CpuRefineWorker::set_rule(const CpuRefineRule& rule) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        const bool same = rule.target_rel_se == rule_.target_rel_se && rule.floor == rule_.floor &&
                          rule.min_paths == rule_.min_paths && rule.max_paths == rule_.max_paths;
        if (same) return;
        rule_ = rule;
        converged_ = false;   // texels may reopen under the new rule
    }
    wake_.notify_all();
}

void CpuRefineWorker::set_visible(std::vector<std::uint8_t> visible) {
    if (visible.size() != sums_.size()) return;
    std::lock_guard<std::mutex> lock(mutex_);
    visible_ = std::move(visible);
}

bool CpuRefineWorker::snapshot(std::vector<float>& sums, std::vector<float>& moments, std::vector<float>& directions) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!changed_) return false;
    changed_ = false;
    sums.resize(sums_.size() * 4);
    moments.resize(sums_.size() * 4);
    directions.resize(sums_.size() * 4);
    for (std::size_t i = 0; i < sums_.size(); ++i) {
        const TexelPathSampler::Sums& s = sums_[i];
        sums[4 * i] = s.rgb.r;
        sums[4 * i + 1] = s.rgb.g;
        sums[4 * i + 2] = s.rgb.b;
        sums[4 * i + 3] = s.paths;
        moments[4 * i] = s.sum_y;
        moments[4 * i + 1] = s.sum_y2;
        moments[4 * i + 2] = s.back;
        moments[4 * i + 3] = s.dropped;
        directions[4 * i] = s.y_dir.x;
        directions[4 * i + 1] = s.y_dir.y;
        directions[4 * i + 2] = s.y_dir.z;
        directions[4 * i + 3] = s.y_dir_norm2;
    }
    return true;
}

std::vector<std::uint32_t> CpuRefineWorker::open_list() {
    std::vector<std::uint32_t> visible, fresh, rest;
    for (std::uint32_t i = 0; i < sums_.size(); ++i) {
        if (refine_texel_closed(sums_[i], rule_)) continue;
        (visible_[i] ? visible : sums_[i].paths < rule_.min_paths ? fresh : rest).push_back(i);
    }
    visible_open_ = visible.size();
    visible.insert(visible.end(), fresh.begin(), fresh.end());
    visible.insert(visible.end(), rest.begin(), rest.end());
    open_ = visible.size();
    return visible;
}

void CpuRefineWorker::run(bool spare) {
    // SCHED_IDLE: Linux runs such a thread only on a core nothing else wants
    // and preempts it at once (the GL driver's threads wait on each other, so
    // even nice 19's small share would stall them); nice 19 where refused.
    if (spare) {
        sched_param none{};
        if (pthread_setschedparam(pthread_self(), SCHED_IDLE, &none) != 0)
            setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 19);
    }
    std::vector<TexelPathSampler::Sums> local;
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stop_) {
        if (paused_) {
            wake_.wait(lock, [&] { return stop_ || !paused_; });
            continue;
        }
        if (next_ >= sweep_.size()) {
            sweep_ = open_list();
            next_ = 0;
            if (sweep_.empty()) {
                converged_ = true;
                wake_.wait(lock, [&] { return stop_ || !converged_.load(); });
                continue;
            }
        }
        const std::size_t begin = next_, end = std::min(sweep_.size(), begin + kChunk);
        next_ = end;
        const std::vector<std::uint32_t> chunk(sweep_.begin() + begin, sweep_.begin() + end);
        const std::uint64_t generation = generation_;
        const std::shared_ptr<const TexelPathSampler> tracer = tracer_;
        local.clear();
        for (std::uint32_t i : chunk) local.push_back(sums_[i]);
        lock.unlock();
        for (std::size_t k = 0; k < chunk.size(); ++k) tracer->add_paths(chunk[k], 1, local[k]);
        lock.lock();
        if (generation != generation_) continue;   // a reset came in between: these paths saw the old lights
        for (std::size_t k = 0; k < chunk.size(); ++k) sums_[chunk[k]] = local[k];
        paths_ += chunk.size();
        changed_ = true;
    }
}

}  // namespace lc
