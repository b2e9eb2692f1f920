// --light specs (engine/light_spec.h): any text gives a light or an
// std::invalid_argument naming the bad key, and a light it returns is finite.
#include "engine/light_spec.h"
#include "tests/fuzz/fuzz_check.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string_view>

namespace {
bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const lc::Light light = lc::parse_light_spec(std::string_view(reinterpret_cast<const char*>(data), size));
        LC_FUZZ_CHECK(finite(light.position) && finite(light.direction) && finite(light.color), "finite vectors");
        LC_FUZZ_CHECK(std::isfinite(light.intensity) && light.intensity >= 0.0f, "a finite, non-negative intensity");
    } catch (const std::invalid_argument&) {
    }
    return 0;
}
