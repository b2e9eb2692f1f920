// Lights given on the command line, and the default light for scenes that
// bring none (none of the shared test scenes carries a punctual light).
//
// A spec is a type followed by space-separated key=value pairs; vectors are
// comma-separated:
//   directional dir=0.3,-1,0.2 color=1,1,1 intensity=3        (lux)
//   point pos=0,1.9,0 color=1,0.9,0.8 intensity=10 range=0    (candela)
//   spot pos=0,1.9,0 dir=0,-1,0 intensity=10 cone=45 inner=30 (degrees)
#pragma once

#include "engine/scene.h"

#include <string_view>

namespace lc {

// Throws std::invalid_argument naming the bad key or value.
Light parse_light_spec(std::string_view spec);

// A sun from above, slightly slanted (directional, 3 lux): directional light
// needs no scene size.
Light default_sun();

}  // namespace lc
