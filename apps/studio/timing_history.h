// Per-stage timings of the render server's recent frames, for the Timing
// panel: the current frame's stages, a history of the GI total, and each
// stage group's share over the last N frames (the groups of
// apps/common/stage_groups.h).
#pragma once

#include "apps/common/stage_groups.h"
#include "gi/lightmap_baker.h"

#include <deque>
#include <map>
#include <string>
#include <vector>

namespace lc {

struct FrameRecord {
    std::uint64_t frame = 0;
    Strategy strategy = Strategy::Idle;
    std::size_t marked = 0;
    double cpu_ms = 0.0, gpu_ms = 0.0;        // sums over the stages
    std::map<std::string, StageTime> stages;
};

struct GroupShare {
    std::string group;
    double cpu_ms = 0.0, gpu_ms = 0.0;       // sums over the frames
    double cpu_share = 0.0, gpu_share = 0.0;  // of the totals, 0..1
};

class TimingHistory {
public:
    explicit TimingHistory(std::size_t capacity = 600) : capacity_(capacity) {}

    void add(std::uint64_t frame, const FrameStats& stats);
    void clear() { frames_.clear(); }

    const std::deque<FrameRecord>& frames() const { return frames_; }
    // The last frame that did GI work (or the last one when none did).
    const FrameRecord* last_busy() const;
    // GPU (or CPU) totals of the last `n` frames, oldest first.
    std::vector<float> totals(std::size_t n, bool gpu) const;
    // Shares per group over the last `n` frames.
    std::vector<GroupShare> shares(std::size_t n) const;

private:
    std::size_t capacity_;
    std::deque<FrameRecord> frames_;
};

}  // namespace lc
