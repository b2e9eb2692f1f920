// A token bucket: `rate` events per second on average, bursts of up to
// `burst`. The server keeps one per client for all its messages and one for
// its light edits (docs/server.md, "Limits").
#pragma once

#include <algorithm>

namespace lc {

class RateLimiter {
public:
    RateLimiter() = default;
    RateLimiter(double rate_per_s, double burst) : rate_(rate_per_s), burst_(burst), tokens_(burst) {}

    // True when an event at time `now_s` (seconds, non-decreasing) is within
    // the limit; it then uses one token. A rate of 0 means no limit.
    bool allow(double now_s) {
        if (rate_ <= 0.0) return true;
        if (last_ >= 0.0) tokens_ = std::min(burst_, tokens_ + (now_s - last_) * rate_);
        last_ = now_s;
        if (tokens_ < 1.0) return false;
        tokens_ -= 1.0;
        return true;
    }

private:
    double rate_ = 0.0, burst_ = 0.0, tokens_ = 0.0, last_ = -1.0;
};

}  // namespace lc
