// Session scripts (apps/common/session.h, docs/vrlm.md): any JSON gives a
// script or a std::runtime_error naming the field, and a script it accepts
// has finite, time-ordered content that pose_at can evaluate.
#include "apps/common/session.h"
#include "tests/fuzz/fuzz_check.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const nlohmann::json doc = nlohmann::json::parse(data, data + size, nullptr, false);
    if (doc.is_discarded()) return 0;
    try {
        const lc::SessionScript script = lc::parse_session_script(doc);
        LC_FUZZ_CHECK(std::isfinite(script.fps) && script.fps > 0.0, "a positive finite frame rate");
        for (std::size_t i = 1; i < script.events.size(); ++i)
            LC_FUZZ_CHECK(script.events[i - 1].time <= script.events[i].time, "events sorted by time");
        const int frames = script.frame_count();
        LC_FUZZ_CHECK(frames >= 0, "a frame count");
        if (!script.poses.empty()) {
            const lc::CameraPose pose = script.pose_at(frames / script.fps * 0.5);
            LC_FUZZ_CHECK(std::isfinite(pose.position.x) && std::isfinite(pose.position.y) && std::isfinite(pose.position.z),
                          "poses evaluate to finite positions");
        }
    } catch (const std::runtime_error&) {
    }
    return 0;
}
