// A server-side session without a network: a scripted camera path and timed
// light events, run frame by frame through the same scheduler and passes the
// server uses (mode "vrlm"), or through the Cloud Baking baseline, which
// recomputes a view-dependent screen-space GI map every frame ("cloud-baking").
#pragma once

#include "engine/camera.h"
#include "engine/scene.h"
#include "gi/dead_reckoning.h"
#include "gi/lightmap_baker.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace lc {

struct LightEvent {
    double time = 0.0;
    enum class Kind { Change, Add, Remove } kind = Kind::Change;
    int light = 0;                   // Change, Remove: index into the current lights
    std::optional<glm::vec3> position, direction, color;
    std::optional<float> intensity;
    Light added;                     // Add
};

struct SessionScript {
    double fps = 30.0;
    int frames = 0;                  // 0: until the last keyframe or pose
    float aspect = 16.0f / 9.0f;
    std::vector<CameraPose> poses;   // explicit poses, or keyframes to interpolate
    bool interpolate = true;         // poses are keyframes (linear position, slerped orientation)
    std::vector<LightEvent> events;  // sorted by time
    std::vector<int> dump_frames;    // frames whose lightmap is written

    CameraPose pose_at(double time) const;
    int frame_count() const;
};

// Parses the JSON format of docs/vrlm.md; throws std::runtime_error naming the
// field that is wrong.
SessionScript parse_session_script(const nlohmann::json& doc);
SessionScript load_session_script(const std::filesystem::path& path);

// The benchmarks' walkthrough at 30 fps: from `start`, the camera moves
// sideways by a tenth of the scene radius while turning for `move` frames,
// then the first light changes (moved or turned, 20 % brighter) and the camera
// stays still for `still` more frames.
SessionScript move_then_light_change(const Scene& scene, const Camera& start, int move, int still);

enum class SessionMode { Vrlm, CloudBaking };

struct SessionOptions {
    SessionMode mode = SessionMode::Vrlm;
    BakeOptions bake;
    int fill_rows_per_frame = 64;
    int client_width = 1920, client_height = 1080;   // the baseline's GI map size
    bool baseline_depth_prepass = true;               // the baseline shades each pixel once (DirectRenderer)
    std::filesystem::path dump_dir;                   // empty: no dumps
};

struct FrameRow {
    int frame = 0;
    double time = 0.0;
    std::string strategy;
    std::size_t marked = 0, marked_diffuse = 0, marked_specular = 0;
    std::size_t depth_maps = 0;     // VRLM depth maps drawn
    std::size_t mark_visited = 0;   // surface texels the marking visited
    std::map<std::string, StageTime> stages;
    double gi_cpu_ms() const;   // all stages
    double gi_gpu_ms() const;
};

struct SessionResult {
    std::vector<FrameRow> rows;
    std::size_t valid_texels = 0;
    int lightmap = 0;
};

// Runs the whole script on an atlased scene (uv1 set). Needs a current GL context.
SessionResult run_session(const Scene& scene, const SessionScript& script, const SessionOptions& options,
                          const std::function<void(int, int)>& progress = {});

void write_session_csv(const SessionResult& result, const std::filesystem::path& path);
nlohmann::json session_json(const SessionResult& result);

}  // namespace lc
