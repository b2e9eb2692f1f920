#include "engine/fault_injection.h"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <mutex>

namespace lc {
namespace {

struct Fault {
    long fire_at = 1;
    bool and_after = true;
    long checks = 0;
};

std::mutex g_mutex;
std::map<std::string, Fault, std::less<>>& faults() {
    static std::map<std::string, Fault, std::less<>> armed;
    return armed;
}

void parse_into(const std::string& spec, std::map<std::string, Fault, std::less<>>& out) {
    out.clear();
    for (std::size_t start = 0; start < spec.size();) {
        std::size_t end = spec.find(',', start);
        if (end == std::string::npos) end = spec.size();
        std::string item = spec.substr(start, end - start);
        Fault f;
        if (const auto at = item.find('@'); at != std::string::npos) {
            f.fire_at = std::max(1L, std::strtol(item.c_str() + at + 1, nullptr, 10));
            f.and_after = item.back() == '+';
            item.resize(at);
        }
        if (!item.empty()) out[item] = f;
        start = end + 1;
    }
}

bool g_loaded = false;

}  // namespace

bool fault_due(std::string_view name) {
    std::lock_guard lock(g_mutex);
    auto& armed = faults();
    if (!g_loaded) {
        g_loaded = true;
        if (const char* env = std::getenv("LIGHTCAST_FAULTS")) parse_into(env, armed);
    }
    const auto it = armed.find(name);
    if (it == armed.end()) return false;
    const long n = ++it->second.checks;
    return it->second.and_after ? n >= it->second.fire_at : n == it->second.fire_at;
}

void set_faults(const std::string& spec) {
    std::lock_guard lock(g_mutex);
    g_loaded = true;
    parse_into(spec, faults());
}

}  // namespace lc
