#include "engine/log.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

namespace lc {
namespace {

LogLevel level_from_env() {
    const char* v = std::getenv("LIGHTCAST_LOG");
    if (!v) return LogLevel::Info;
    if (!std::strcmp(v, "error")) return LogLevel::Error;
    if (!std::strcmp(v, "warn")) return LogLevel::Warn;
    if (!std::strcmp(v, "debug")) return LogLevel::Debug;
    return LogLevel::Info;
}

LogLevel& current_level() {
    static LogLevel level = level_from_env();
    return level;
}

}  // namespace

LogLevel log_level() { return current_level(); }
void set_log_level(LogLevel level) { current_level() = level; }

void log_line(LogLevel level, std::string_view message) {
    static std::mutex mutex;
    static const char* const prefix[] = {"error: ", "warning: ", "", "debug: "};
    std::lock_guard lock(mutex);
    std::fprintf(stderr, "%s%.*s\n", prefix[static_cast<int>(level)],
                 static_cast<int>(message.size()), message.data());
}

}  // namespace lc
