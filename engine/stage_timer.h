// Per-stage CPU and GPU timings. CPU time is the wall time the stage
// took, waiting for its GL work included (each stage ends with glFinish, so
// no stage's work is billed to the next); GPU time is the difference of two
// GL_TIMESTAMP queries around the stage's GL work. On software renderers
// (llvmpipe) the "GPU" is the CPU and timestamps miss deferred rasterization,
// so there GPU time is the stage's wall time too.
#pragma once

#include "engine/gl_objects.h"

#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace lc {

struct StageTime {
    double cpu_ms = 0.0;
    double gpu_ms = 0.0;
    int runs = 0;

    // Another timer's totals for the same stage, folded in.
    StageTime& operator+=(const StageTime& t) {
        cpu_ms += t.cpu_ms;
        gpu_ms += t.gpu_ms;
        runs += t.runs;
        return *this;
    }
};

class StageTimer {
public:
    StageTimer();
    StageTimer(const StageTimer&) = delete;
    StageTimer& operator=(const StageTimer&) = delete;
    ~StageTimer();

    // Starts timing `stage`; stages do not nest.
    void begin(const std::string& stage);
    void end();

    // Waits for the GPU results and folds them into the totals.
    const std::map<std::string, StageTime>& totals();
    void reset();

private:
    struct Pending {
        std::string stage;
        GLuint begin, end;
    };
    std::map<std::string, StageTime> totals_;
    std::vector<Pending> pending_;
    std::vector<GLuint> free_queries_;
    std::string current_;
    GLuint current_query_ = 0;
    GLuint take_query();
    bool software_ = false;
    std::chrono::steady_clock::time_point started_;
};

// RAII helper: StageScope scope(timer, "voxelize");
class StageScope {
public:
    StageScope(StageTimer* timer, const std::string& stage) : timer_(timer) { if (timer_) timer_->begin(stage); }
    ~StageScope() { if (timer_) timer_->end(); }
    StageScope(const StageScope&) = delete;
    StageScope& operator=(const StageScope&) = delete;

private:
    StageTimer* timer_;
};

}  // namespace lc
