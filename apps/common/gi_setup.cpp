#include "apps/common/gi_setup.h"

#include "apps/common/progress.h"
#include "apps/common/render_server.h"
#include "gi/reference_cache.h"

#include <string>

namespace lc {

// Whether serve and the studio refine unless told (docs/refinement.md says why).
constexpr const char* kDefaultRefine = "on";
// What the lightmap's A holds unless told (docs/gi.md, directional specular, says why).
constexpr const char* kDefaultSpecular = "view";

void add_gi_options(ArgParser& args) {
    args.option("--lightmap", "N", "lightmap resolution in texels (N x N)", "1024")
        .option("--voxels", "V", "voxel grid resolution per edge (power of two, 8..512)", "128")
        .option("--cones", "C", "diffuse cones over the hemisphere (1..32)", "6")
        .option("--cone-aperture", "DEG", "full diffuse cone aperture (default: cones tile the hemisphere)")
        .option("--cone-step", "F",
                "march step of every cone as a fraction of its footprint's diameter (0.1..2; longer steps\n"
                "are cheaper, opacity is corrected for the step length, see docs/gi.md)",
                "0.5")
        .option("--bounces", "B", "light bounces: 1 = the paper's single bounce; each more feeds the lightmap's\n"
                "reflected light back into the voxels (the server adds them over frames after a light change)", "3")
        .option("--bounce-tail", "on|off",
                "from 3 bounces: the last one also carries the rest of the series, extrapolated from\n"
                "the ratio of the last two bounces (a geometric tail: about infinitely many bounces)",
                "on")
        .option("--area-lights", "N",
                "emissive surfaces lit analytically as at most N area lights (0..16; 0 = their emission\n"
                "reaches other surfaces only through the voxel cones)",
                "8")
        .option("--specular", "view|directional",
                "the lightmap's specular part: view = A is the luminance along one eye's reflected\n"
                "direction (the paper; serve traces it per client); directional = view-independent: the\n"
                "gradient of the incident luminance beside RGB, each client evaluates it for its own eye\n"
                "(one stream for every viewer, camera moves cost nothing)",
                kDefaultSpecular)
        .option("--direction-smoothing", "R",
                "--specular directional: the gradient is averaged over the texels within R of each on the same\n"
                "surface (0 = each texel its own cones; smoothing saves stream bytes, see docs/gi.md)",
                "1");
}

BakeOptions bake_options_from_args(const ArgParser& args) {
    BakeOptions o;
    o.lightmap = parse_int("--lightmap", args.require("--lightmap"), 8, 8192);
    o.voxels = parse_int("--voxels", args.require("--voxels"), 8, 512);
    if (o.voxels & (o.voxels - 1)) throw UsageError("--voxels must be a power of two");
    o.cones.diffuse_cones = parse_int("--cones", args.require("--cones"), 1, 32);
    if (auto a = args.get("--cone-aperture")) {
        o.cones.aperture_deg = parse_float("--cone-aperture", *a);
        if (!(o.cones.aperture_deg > 0.0f && o.cones.aperture_deg < 180.0f))
            throw UsageError("--cone-aperture must be between 0 and 180 degrees");
    }
    o.cones.step = parse_float("--cone-step", args.require("--cone-step"));
    if (!(o.cones.step >= 0.1f && o.cones.step <= 2.0f)) throw UsageError("--cone-step must be between 0.1 and 2");
    o.bounces = parse_int("--bounces", args.require("--bounces"), 1, 16);
    const std::string tail = args.require("--bounce-tail");
    if (tail != "on" && tail != "off") throw UsageError("--bounce-tail must be on or off");
    o.bounce_tail = tail == "on";
    o.area_lights = parse_int("--area-lights", args.require("--area-lights"), 0, kMaxAreaLights);
    try {
        o.specular = parse_specular_mode(args.require("--specular"));
    } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--specular: ") + e.what());
    }
    o.direction_smoothing = parse_int("--direction-smoothing", args.require("--direction-smoothing"), 0, 8);
    return o;
}

void add_refine_options(ArgParser& args) {
    args.option("--refine-target-se", "X",
                "refinement: a texel stops when the standard error of its path-traced luminance is at most\n"
                "X x max(its luminance, 1 % of the mean)", "0.03")
        .option("--refine-min-paths", "N", "refinement: paths a texel takes before it may stop", "16")
        .option("--refine-engine", "ENGINE",
                "refinement: auto, gpu or cpu: who traces the paths: compute shaders on the GL device (gpu),\n"
                "or Embree on CPU threads in the background (cpu); auto = cpu when the GL is a software\n"
                "rasterizer (llvmpipe)", "auto")
        .option("--refine-threads", "N",
                "refinement, cpu engine: worker threads (0 = all cores but one, plus one at the lowest priority\n"
                "that takes what the last core leaves idle)", "0")
        .option("--refine-filter", "R",
                "refinement: an open texel pools the paths of neighbours within R texels on the same surface\n"
                "whose means agree with its own within their standard errors (0 = off; converged texels never)", "2")
        .option("--refine-filter-sigmas", "K",
                "refinement: the agreement: a neighbour whose mean differs from the texel's by K combined\n"
                "standard errors counts e^-1/2 (smaller: less pooling, less bias)", "1")
        .option("--refine-blend", "on|off",
                "refinement: publish the inverse-variance blend of the cone-traced and path-traced values\n"
                "(off: the path-traced mean alone, noisy at first; for comparisons)", "on");
}

RefineOptions refine_options_from_args(const ArgParser& args) {
    RefineOptions o;
    o.target_rel_se = parse_float("--refine-target-se", args.require("--refine-target-se"));
    if (!(o.target_rel_se > 0.0 && o.target_rel_se < 10.0)) throw UsageError("--refine-target-se must be in (0, 10)");
    o.min_paths = parse_int("--refine-min-paths", args.require("--refine-min-paths"), 2, 1 << 16);
    const std::string engine = args.require("--refine-engine");
    if (engine == "auto") o.engine = RefineEngine::Auto;
    else if (engine == "gpu") o.engine = RefineEngine::Gpu;
    else if (engine == "cpu") o.engine = RefineEngine::Cpu;
    else throw UsageError("--refine-engine must be auto, gpu or cpu");
    o.cpu_threads = parse_int("--refine-threads", args.require("--refine-threads"), 0, 1024);
    o.filter_radius = parse_int("--refine-filter", args.require("--refine-filter"), 0, 8);
    o.filter_sigmas = parse_float("--refine-filter-sigmas", args.require("--refine-filter-sigmas"));
    if (!(o.filter_sigmas > 0.0 && o.filter_sigmas <= 100.0)) throw UsageError("--refine-filter-sigmas must be in (0, 100]");
    const std::string blend = args.require("--refine-blend");
    if (blend != "on" && blend != "off") throw UsageError("--refine-blend must be on or off");
    o.blend = blend == "on";
    return o;
}

void add_server_refine_options(ArgParser& args) {
    args.option("--refine", "on|off",
                "progressive refinement: spare frame time goes to path tracing the lightmap (visible texels\n"
                "first) until every texel reaches --refine-target-se; clients get the blend of the\n"
                "cone-traced and path-traced light (see docs/refinement.md)", kDefaultRefine)
        .option("--refine-ms", "MS", "refinement: path tracing per frame at most (and never past the frame period)", "20");
    add_refine_options(args);
}

namespace {
bool either(const ArgParser& args, const char* flag, const char* yes, const char* no) {
    return parse_either(flag, args.require(flag), yes, no);
}
}  // namespace

void add_stream_options(ArgParser& args) {
    args.option("--hold-out-of-view", "on|off",
                "while a light change settles (the fill and its fed-back bounces), stream the texels in view\n"
                "as they are computed and the rest once, settled, in one frame; off: every texel each time it\n"
                "changes (docs/server.md)", "on")
        .option("--hold-bounces", "on|off",
                "with the hold: the texels in view too get a light change's fed-back bounces once, settled,\n"
                "instead of as each bounce's fill reaches them (they show its first bounce until then); no\n"
                "effect with --hold-out-of-view off", "on")
        .option("--quantizer", "steady|adaptive",
                "with --crf: steady = every frame at one quantizer (x264 qcomp 1, no adaptive quantization), so\n"
                "a frame that changes little costs little; adaptive = x264's defaults for pictures, which\n"
                "spend the frames after a large change refining it (docs/codec.md)", "steady")
        .option("--direction-qp", "D",
                "with --specular directional: added to the quantizer of the gradient half of the frame\n"
                "(-51..51; +6 doubles its quantizer step): fewer bytes for a coarser specular tilt\n"
                "(docs/codec.md, \"The gradient's quantizer\")", "0");
}

void StreamChoices::apply_to(RenderServerOptions& server) const {
    server.hold_out_of_view = hold_out_of_view;
    server.hold_bounces = hold_bounces;
    server.codec.steady_quantizer = steady_quantizer;
    server.codec.direction_qp_offset = direction_qp_offset;
}

StreamChoices stream_choices_from_args(const ArgParser& args) {
    StreamChoices s;
    s.hold_out_of_view = either(args, "--hold-out-of-view", "on", "off");
    s.hold_bounces = either(args, "--hold-bounces", "on", "off");
    s.steady_quantizer = either(args, "--quantizer", "steady", "adaptive");
    s.direction_qp_offset = parse_float("--direction-qp", args.require("--direction-qp"));
    if (!(s.direction_qp_offset >= -51.0f && s.direction_qp_offset <= 51.0f))
        throw UsageError("--direction-qp must be in -51..51");
    return s;
}

ServerRefine server_refine_from_args(const ArgParser& args) {
    ServerRefine r;
    r.on = either(args, "--refine", "on", "off");
    r.budget_ms = parse_float("--refine-ms", args.require("--refine-ms"));
    if (!(r.budget_ms > 0.0 && r.budget_ms <= 10000.0)) throw UsageError("--refine-ms must be in (0, 10000]");
    r.options = refine_options_from_args(args);
    return r;
}

void add_reference_sampling_options(ArgParser& args) {
    args.option("--spp", "N", "reference paths per texel when traced here (the minimum with a target; 128 =\n"
                "8 batches of 16 stratified paths)", "128")
        .option("--target-rel-se", "X", "reference: more paths per texel until SE / max(Y, 1 % of the mean) <= X\n"
                "(0 = exactly --spp)", "0.03")
        .option("--max-spp", "N", "reference: the most paths per texel with a target",
                std::to_string(kDefaultReferenceMaxSpp))
        .option("--max-bounces", "B", "reference bounces (16 = converged)", "16")
        .option("--reference-cache", "DIR",
                "reference cache folder (default $LIGHTCAST_CACHE_DIR, else $XDG_CACHE_HOME/lightcast/references,\n"
                "else ~/.cache/lightcast/references)")
        .flag("--no-reference-cache", "always trace the references, store nothing");
}

ReferenceOptions reference_sampling_from_args(const ArgParser& args) {
    ReferenceOptions o;
    o.spp = parse_int("--spp", args.require("--spp"), 1, 1 << 20);
    o.max_bounces = parse_int("--max-bounces", args.require("--max-bounces"), 1, 1000);
    o.target_rel_se = parse_float("--target-rel-se", args.require("--target-rel-se"));
    if (!(o.target_rel_se >= 0.0)) throw UsageError("--target-rel-se must be >= 0");
    if (o.target_rel_se > 0.0) o.max_spp = parse_int("--max-spp", args.require("--max-spp"), o.spp, 1 << 24);
    return o;
}

std::optional<std::filesystem::path> reference_cache_from_args(const ArgParser& args) {
    return reference_cache_dir(args.has("--no-reference-cache"), args.get("--reference-cache"));
}

AtlasStats atlas_for_lightmap(Scene& scene, int lightmap_resolution) {
    AtlasOptions options;
    options.resolution = lightmap_resolution;
    ProgressReporter progress("atlas");
    options.progress = [&](const std::string& stage, float done) { progress(stage, done); };
    return atlas_scene(scene, options);
}

nlohmann::json atlas_stats_json(const AtlasStats& s) {
    return {{"resolution", s.resolution},
            {"charts", s.charts},
            {"triangles", s.triangles},
            {"utilization", s.utilization},
            {"overlapping_texels", s.overlapping_texels},
            {"min_padding_texels", s.min_padding_texels},
            {"texels_per_meter", s.texels_per_meter},
            {"generated", s.generated},
            {"seconds", s.seconds}};
}

nlohmann::json bake_stats_json(const BakeStats& s, const BakeOptions& o) {
    nlohmann::json stages = nlohmann::json::object();
    double cpu = 0.0, gpu = 0.0;
    for (const auto& [name, t] : s.stages) {
        stages[name] = {{"cpu_ms", t.cpu_ms}, {"gpu_ms", t.gpu_ms}, {"runs", t.runs}};
        cpu += t.cpu_ms;
        gpu += t.gpu_ms;
    }
    return {{"lightmap", s.lightmap},
            {"valid_texels", s.valid_texels},
            {"voxel_resolution", s.voxel_resolution},
            {"filled_voxels", s.filled_voxels},
            {"nan_texels", s.nan_texels},
            {"bounces", s.bounces},
            {"diffuse_cones", o.cones.diffuse_cones},
            {"cone_aperture_deg", glm::degrees(2.0f * std::atan(diffuse_cone_tan(o.cones)))},
            {"cone_step", o.cones.step},
            {"stages", stages},
            {"total_cpu_ms", cpu},
            {"total_gpu_ms", gpu}};
}

}  // namespace lc
