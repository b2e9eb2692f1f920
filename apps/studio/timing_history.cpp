#include "apps/studio/timing_history.h"

#include <algorithm>

namespace lc {

void TimingHistory::add(std::uint64_t frame, const FrameStats& stats) {
    FrameRecord r;
    r.frame = frame;
    r.strategy = stats.strategy;
    r.marked = stats.marked;
    r.stages = stats.stages;
    for (const auto& [name, t] : stats.stages) {
        r.cpu_ms += t.cpu_ms;
        r.gpu_ms += t.gpu_ms;
    }
    frames_.push_back(std::move(r));
    while (frames_.size() > capacity_) frames_.pop_front();
}

const FrameRecord* TimingHistory::last_busy() const {
    for (auto it = frames_.rbegin(); it != frames_.rend(); ++it)
        if (it->strategy != Strategy::Idle) return &*it;
    return frames_.empty() ? nullptr : &frames_.back();
}

std::vector<float> TimingHistory::totals(std::size_t n, bool gpu) const {
    n = std::min(n, frames_.size());
    std::vector<float> out;
    out.reserve(n);
    for (std::size_t i = frames_.size() - n; i < frames_.size(); ++i)
        out.push_back(static_cast<float>(gpu ? frames_[i].gpu_ms : frames_[i].cpu_ms));
    return out;
}

std::vector<GroupShare> TimingHistory::shares(std::size_t n) const {
    n = std::min(n, frames_.size());
    std::map<std::string, GroupShare> by_group;
    double cpu = 0.0, gpu = 0.0;
    for (std::size_t i = frames_.size() - n; i < frames_.size(); ++i)
        for (const auto& [name, t] : frames_[i].stages) {
            GroupShare& g = by_group[stage_group(name)];
            g.cpu_ms += t.cpu_ms;
            g.gpu_ms += t.gpu_ms;
            cpu += t.cpu_ms;
            gpu += t.gpu_ms;
        }
    std::vector<GroupShare> out;
    for (const std::string& name : stage_groups()) {
        auto it = by_group.find(name);
        GroupShare g = it == by_group.end() ? GroupShare{} : it->second;
        g.group = name;
        g.cpu_share = cpu > 0.0 ? g.cpu_ms / cpu : 0.0;
        g.gpu_share = gpu > 0.0 ? g.gpu_ms / gpu : 0.0;
        out.push_back(g);
    }
    return out;
}

}  // namespace lc
