// The paper's figure 10 groups of the per-stage timings (voxel update, marking,
// diffuse, specular, dilate), plus encode and other: one mapping for bench
// vrlm's figure and the studio's Timing panel.
#pragma once

#include <string>
#include <vector>

namespace lc {

// The group of a StageTimer stage name ("other" for names outside the groups).
const char* stage_group(const std::string& stage);
// The groups in display order.
const std::vector<std::string>& stage_groups();

}  // namespace lc
