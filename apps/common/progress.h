// Progress lines for long work: silent for the first second, then at most
// one line a second per stage, so short runs stay quiet.
#pragma once

#include "engine/log.h"

#include <chrono>
#include <string>

namespace lc {

class ProgressReporter {
public:
    explicit ProgressReporter(std::string task) : task_(std::move(task)) {}

    void operator()(const std::string& stage, float done) {
        const auto now = std::chrono::steady_clock::now();
        if (now - start_ < std::chrono::seconds(1)) return;
        if (stage == stage_ && now - last_ < std::chrono::seconds(1)) return;
        stage_ = stage;
        last_ = now;
        log_info(task_, ": ", stage, " ", static_cast<int>(done * 100.0f), " %");
    }

private:
    std::string task_, stage_;
    std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_{};
};

}  // namespace lc
