#include "apps/common/stage_groups.h"

namespace lc {

const char* stage_group(const std::string& stage) {
    if (stage == "voxelize" || stage == "inject" || stage == "mipmap" || stage == "shadow" || stage == "tsg" ||
        stage == "area_lights")
        return "voxel update";
    if (stage == "mark") return "marking";
    if (stage == "diffuse" || stage == "bounce") return "diffuse";
    if (stage == "specular" || stage == "specular_clients") return "specular";
    // Directional mode's gradient: smoothed and dilated after the trace.
    if (stage == "dilate" || stage == "smooth_direction" || stage == "dilate_direction") return "dilate";
    if (stage == "encode") return "encode";
    return "other";
}

const std::vector<std::string>& stage_groups() {
    static const std::vector<std::string> groups = {"voxel update", "marking", "diffuse", "specular",
                                                    "dilate",       "encode",  "other"};
    return groups;
}

}  // namespace lc
