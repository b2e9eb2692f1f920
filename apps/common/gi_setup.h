// Flags shared by the commands that compute GI (--lightmap, --voxels,
// --cones, --cone-aperture, --bounces, --area-lights) and the atlas step they all need.
#pragma once

#include "apps/common/cli_args.h"
#include "engine/atlas.h"
#include "gi/lightmap_baker.h"

#include <nlohmann/json.hpp>

namespace lc {

void add_gi_options(ArgParser& args);
BakeOptions bake_options_from_args(const ArgParser& args);

// Atlases the scene at the lightmap resolution (keeps a valid TEXCOORD_1).
AtlasStats atlas_for_lightmap(Scene& scene, int lightmap_resolution);

nlohmann::json atlas_stats_json(const AtlasStats& stats);
nlohmann::json bake_stats_json(const BakeStats& stats, const BakeOptions& options);

}  // namespace lc
