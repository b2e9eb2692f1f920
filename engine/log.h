// Minimal leveled logging to stderr. Level from LIGHTCAST_LOG (error, warn,
// info, debug); info by default. Messages are built from any streamable
// values: log_warn("mesh ", name, ": ", n, " triangles dropped").
#pragma once

#include <sstream>
#include <string>
#include <string_view>
#include <utility>

namespace lc {

enum class LogLevel { Error = 0, Warn = 1, Info = 2, Debug = 3 };

LogLevel log_level();
void set_log_level(LogLevel level);
void log_line(LogLevel level, std::string_view message);

// Concatenates streamable values into a string.
template <class... Args>
std::string cat(Args&&... args) {
    std::ostringstream out;
    (out << ... << std::forward<Args>(args));
    return out.str();
}

template <class... Args> void log_error(Args&&... a) { log_line(LogLevel::Error, cat(std::forward<Args>(a)...)); }
template <class... Args> void log_warn(Args&&... a) { if (log_level() >= LogLevel::Warn) log_line(LogLevel::Warn, cat(std::forward<Args>(a)...)); }
template <class... Args> void log_info(Args&&... a) { if (log_level() >= LogLevel::Info) log_line(LogLevel::Info, cat(std::forward<Args>(a)...)); }
template <class... Args> void log_debug(Args&&... a) { if (log_level() >= LogLevel::Debug) log_line(LogLevel::Debug, cat(std::forward<Args>(a)...)); }

}  // namespace lc
