// Flags shared by the commands that compute GI (--lightmap, --voxels,
// --cones, --cone-aperture, --bounces, --area-lights) and the atlas step they all need.
#pragma once

#include "apps/common/cli_args.h"
#include "engine/atlas.h"
#include "gi/lightmap_baker.h"
#include "gi/lightmap_refiner.h"
#include "gi/reference_tracer.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>

namespace lc {

struct RenderServerOptions;

void add_gi_options(ArgParser& args);
BakeOptions bake_options_from_args(const ArgParser& args);

// Progressive path-traced refinement (--refine-target-se, --refine-min-paths);
// the commands add their own on/off and budget flags.
void add_refine_options(ArgParser& args);
RefineOptions refine_options_from_args(const ArgParser& args);
// The server loop's (serve, studio): --refine on|off, --refine-ms, plus the above.
struct ServerRefine {
    bool on = false;
    double budget_ms = 0.0;
    RefineOptions options;
};
void add_server_refine_options(ArgParser& args);
ServerRefine server_refine_from_args(const ArgParser& args);

// What a server streams: --hold-out-of-view on|off and --hold-bounces on|off
// (RenderServerOptions::hold_out_of_view, hold_bounces: while a light change
// settles), --quantizer steady|adaptive (CodecOptions::steady_quantizer) and
// --direction-qp D (CodecOptions::direction_qp_offset).
struct StreamChoices {
    bool hold_out_of_view = true;
    bool hold_bounces = true;
    bool steady_quantizer = true;
    float direction_qp_offset = 0.0f;
    void apply_to(RenderServerOptions& server) const;   // the holds and the codec's two
};
void add_stream_options(ArgParser& args);
StreamChoices stream_choices_from_args(const ArgParser& args);

// The converged reference the benchmarks measure against (--spp,
// --target-rel-se, --max-spp, --max-bounces, --reference-cache,
// --no-reference-cache): bench sweep and bench refine, same flags, same cache keys.
void add_reference_sampling_options(ArgParser& args);
ReferenceOptions reference_sampling_from_args(const ArgParser& args);
std::optional<std::filesystem::path> reference_cache_from_args(const ArgParser& args);

// Atlases the scene at the lightmap resolution (keeps a valid TEXCOORD_1).
AtlasStats atlas_for_lightmap(Scene& scene, int lightmap_resolution);

nlohmann::json atlas_stats_json(const AtlasStats& stats);
nlohmann::json bake_stats_json(const BakeStats& stats, const BakeOptions& options);

}  // namespace lc
