// VRLM: camera prediction, the update scheduler, marking, and the per-frame
// pipeline's results against full bakes.
#include "engine/mesh_builder.h"
#include "engine/scene_loader.h"
#include "gi/dead_reckoning.h"
#include "gi/update_scheduler.h"
#include "tests/gi_fixture.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <iostream>
#include <random>

using namespace lc;

namespace {

float angle_between(const glm::quat& a, const glm::quat& b) {
    return 2.0f * std::acos(std::min(1.0f, std::abs(glm::dot(glm::normalize(a), glm::normalize(b)))));
}

struct PredictionError {
    double position = 0.0;   // mean over frames, world units
    double angle = 0.0;      // mean, radians
    double worst_position = 0.0;
};

// Feeds `path(t)` sampled at `dt` into dead reckoning and compares the two
// predicted poses with the path's true poses.
template <class Path>
PredictionError run_path(Path path, int frames, double dt, int skip = 4) {
    DeadReckoning dr;
    PredictionError e;
    int n = 0;
    for (int f = 0; f < frames; ++f) {
        dr.add(path(f * dt, f));
        if (f < skip) continue;
        const auto predicted = dr.predict();
        for (int k = 0; k < 2; ++k) {
            const CameraPose truth = path((f + k + 1) * dt, -1);
            const double d = glm::length(predicted[k].position - truth.position);
            e.position += d;
            e.worst_position = std::max(e.worst_position, d);
            e.angle += angle_between(predicted[k].orientation, truth.orientation);
            ++n;
        }
    }
    e.position /= n;
    e.angle /= n;
    return e;
}

std::size_t texel_nearest(const FloatImage& positions, glm::vec3 p, float* distance = nullptr) {
    std::size_t best = 0;
    float best_d = 1e30f;
    for (std::size_t i = 0; i < positions.rgba.size() / 4; ++i) {
        if (positions.rgba[i * 4 + 3] < 1.0f) continue;
        const float d = glm::length(glm::vec3(positions.rgba[i * 4], positions.rgba[i * 4 + 1], positions.rgba[i * 4 + 2]) - p);
        if (d < best_d) { best_d = d; best = i; }
    }
    if (distance) *distance = best_d;
    return best;
}

double max_abs_difference(const FloatImage& a, const FloatImage& b, int channels_from, int channels_to) {
    double worst = 0.0;
    for (std::size_t i = 0; i < a.rgba.size(); i += 4)
        for (int c = channels_from; c < channels_to; ++c)
            worst = std::max(worst, double(std::abs(a.rgba[i + c] - b.rgba[i + c])));
    return worst;
}

// An 8 m floor under a sun with `wall` (material 1, or 0 with one
// material) standing on it, baked at `lightmap` texels and 32³ voxels.
std::unique_ptr<test::BakedScene> bake_floor_with_wall(std::vector<Material> materials, Mesh wall, int lightmap,
                                                        const MarkerOptions& marker = {}) {
    Scene scene;
    scene.materials = std::move(materials);
    scene.meshes.push_back(MeshBuilder("floor", 0).quad({-4, 0, 4}, {4, 0, 4}, {4, 0, -4}, {-4, 0, -4}, 4).build());
    scene.meshes.push_back(std::move(wall));
    Light sun;
    sun.type = LightType::Directional;
    sun.direction = glm::normalize(glm::vec3(0.3f, -1, 0.2f));
    scene.lights = {sun};
    BakeOptions o;
    o.lightmap = lightmap;
    o.voxels = 32;
    o.marker = marker;
    return test::bake_scene(scene, o);
}

}  // namespace

TEST_CASE("dead reckoning on constant-velocity, turning, stopping and jittery paths", "[vrlm][prediction]") {
    const double dt = 1.0 / 30.0;
    const float fov = glm::radians(60.0f);
    const PredictionError straight = run_path([&](double t, int) {
        return pose_looking_at(t, glm::vec3(1.5f * t, 1.0f, 0.0f), glm::vec3(1.5f * t + 1.0f, 1.0f, -1.0f), fov, 1.6f);
    }, 60, dt);
    // Orbiting a point at 0.5 rad/s, radius 3, always looking at the centre.
    const PredictionError turning = run_path([&](double t, int) {
        const float a = 0.5f * float(t);
        return pose_looking_at(t, glm::vec3(3.0f * std::cos(a), 1.0f, 3.0f * std::sin(a)), glm::vec3(0, 1, 0), fov, 1.6f);
    }, 90, dt);
    // Moving at 2 m/s, then stopped from t = 1 s.
    const PredictionError stopping = run_path([&](double t, int) {
        const float x = 2.0f * float(std::min(t, 1.0));
        return pose_looking_at(t, glm::vec3(x, 1, 0), glm::vec3(x + 1, 1, 0), fov, 1.6f);
    }, 90, dt);
    // Constant velocity with +-1 cm of tracking noise on every reported pose.
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> noise(-0.01f, 0.01f);
    std::vector<glm::vec3> jitter(200);
    for (glm::vec3& j : jitter) j = glm::vec3(noise(rng), noise(rng), noise(rng));
    const PredictionError jittery = run_path([&](double t, int frame) {
        const glm::vec3 offset = frame >= 0 ? jitter[frame] : glm::vec3(0.0f);   // the truth has no noise
        return pose_looking_at(t, glm::vec3(1.0f * t, 1, 0) + offset, glm::vec3(1.0f * t + 1, 1, -1), fov, 1.6f);
    }, 120, dt);
    std::cout << "prediction error (mean position, worst position, mean angle in degrees):\n"
              << "  constant velocity " << straight.position << ", " << straight.worst_position << ", " << glm::degrees(straight.angle) << "\n"
              << "  turning           " << turning.position << ", " << turning.worst_position << ", " << glm::degrees(turning.angle) << "\n"
              << "  stopping          " << stopping.position << ", " << stopping.worst_position << ", " << glm::degrees(stopping.angle) << "\n"
              << "  jittery (+-1 cm)  " << jittery.position << ", " << jittery.worst_position << ", " << glm::degrees(jittery.angle) << "\n";
    CHECK(straight.worst_position < 1e-4);   // exact up to float rounding
    CHECK(straight.angle < 1e-3);
    // On a circle the linear extrapolation misses by about v^2 t^2 / 2r over two frames.
    const double v = 1.5, r = 3.0, t2 = 2 * dt;
    CHECK(turning.worst_position < v * v * t2 * t2 / (2 * r) * 4 + 1e-3);
    CHECK(turning.angle < glm::radians(0.5));
    // Stopping: the fit lags for one window, at most the distance moved in ~window + 2 frames.
    CHECK(stopping.worst_position < 2.0 * dt * 6);
    CHECK(stopping.position < 0.02);
    // Noise of +-1 cm: the least-squares fit keeps the error at that order.
    CHECK(jittery.position < 0.03);
}

TEST_CASE("dead reckoning ignores bad poses and measures the frame interval", "[vrlm][prediction]") {
    DeadReckoning dr;
    CHECK(dr.add(pose_looking_at(0.0, {0, 0, 0}, {0, 0, -1}, 1.0f, 1.5f)));
    CHECK(dr.add(pose_looking_at(0.02, {0.02f, 0, 0}, {0.02f, 0, -1}, 1.0f, 1.5f)));
    CHECK_FALSE(dr.add(pose_looking_at(0.01, {5, 0, 0}, {5, 0, -1}, 1.0f, 1.5f)));   // older
    CameraPose nan = pose_looking_at(0.05, {0, 0, 0}, {0, 0, -1}, 1.0f, 1.5f);
    nan.position.x = std::nanf("");
    CHECK_FALSE(dr.add(nan));
    CHECK(dr.add(pose_looking_at(0.04, {0.04f, 0, 0}, {0.04f, 0, -1}, 1.0f, 1.5f)));
    CHECK(dr.add(pose_looking_at(2.04, {0.04f, 0, 0}, {0.04f, 0, -1}, 1.0f, 1.5f)));   // a 2 s stall
    CHECK(dr.frame_interval() == Approx(0.02));
    const auto p = dr.predict();
    CHECK(p[0].time == Approx(2.06));
    CHECK(std::isfinite(p[1].position.x));
}

TEST_CASE("the scheduler follows the paper's strategies", "[vrlm][scheduler]") {
    SchedulerOptions o;
    o.lightmap = 100;
    o.fill_rows_per_frame = 30;
    UpdateScheduler s(o);
    FramePlan p = s.plan({});
    CHECK(p.strategy == Strategy::Full);
    CHECK(p.trace_all);
    CHECK(p.reinject);

    p = s.plan({false, true, false});
    CHECK(p.strategy == Strategy::CameraOnly);
    CHECK(p.visible_specular);
    CHECK_FALSE(p.visible_diffuse);
    CHECK_FALSE(p.reinject);

    p = s.plan({false, false, true});
    CHECK(p.strategy == Strategy::LightChange);
    CHECK(p.reinject);
    CHECK(p.stale_all);
    CHECK(p.visible_diffuse);
    CHECK(p.visible_specular);

    // Lights still: the fill sweeps all rows in budget-sized bands.
    std::vector<std::pair<int, int>> bands;
    while (true) {
        p = s.plan({});
        if (p.strategy != Strategy::Fill) break;
        bands.emplace_back(p.fill_row_begin, p.fill_row_end);
    }
    REQUIRE(bands.size() == 4);
    CHECK(bands.front().first == 0);
    CHECK(bands.back().second == 100);
    for (std::size_t i = 1; i < bands.size(); ++i) CHECK(bands[i].first == bands[i - 1].second);
    CHECK(p.strategy == Strategy::Idle);
    CHECK_FALSE(p.mark_visible);

    // A camera move during the fill also refreshes what is in view.
    s.plan({false, false, true});
    p = s.plan({false, true, false});
    CHECK(p.strategy == Strategy::Fill);
    CHECK(p.visible_specular);
    CHECK(p.visible_diffuse);
    // A new light change restarts the sweep.
    p = s.plan({false, false, true});
    CHECK(p.strategy == Strategy::LightChange);
    CHECK(s.plan({}).fill_row_begin == 0);
}

TEST_CASE("marking: in view, only in a predicted view, and behind an occluder", "[vrlm][mark]") {
    Material white;
    white.base_color = glm::vec4(0.7f, 0.7f, 0.7f, 1.0f);
    auto b = bake_floor_with_wall({white}, MeshBuilder("wall", 0).box({-0.1f, 0, -4}, {0.1f, 2.5f, 4}, 0.0f, false).build(), 128);

    const float fov = glm::radians(60.0f);
    const CameraPose now = pose_looking_at(0.0, {-3, 1, 0}, {0, 0.5f, 0}, fov, 1.5f);          // at the wall
    const CameraPose later = pose_looking_at(0.066, {-3, 1, 0}, {-3.5f, 0.0f, 3.0f}, fov, 1.5f);   // turned round
    FramePlan plan;
    plan.strategy = Strategy::CameraOnly;
    plan.mark_visible = true;
    plan.visible_specular = true;
    const FrameStats frame = b->baker->run_frame(plan, {now, now, later});
    const std::vector<std::uint8_t> marks = b->baker->marker().read_markmap();
    // The tracer's list holds exactly the marked texels, and only surface
    // texels are marked (the pass visits the TSG's listed surface texels).
    std::size_t marked_in_map = 0, marked_without_surface = 0;
    for (std::size_t i = 0; i < marks.size(); ++i) {
        marked_in_map += marks[i] != 0;
        marked_without_surface += marks[i] != 0 && b->positions.rgba[i * 4 + 3] <= 0.0f;
    }
    CHECK(frame.marked == marked_in_map);
    CHECK(marked_without_surface == 0);
    CHECK(b->baker->marker().valid_texels() == b->baker->tsg().count_valid());
    CHECK(b->stats.valid_texels == b->baker->tsg().count_valid());   // the bake marks every surface texel

    float d0, d1, d2;
    const std::size_t in_view = texel_nearest(b->positions, {-1.5f, 0.0f, 0.0f}, &d0);          // floor before the wall
    const std::size_t predicted = texel_nearest(b->positions, {-3.4f, 0.0f, 2.6f}, &d1);        // behind the current camera
    const std::size_t occluded = texel_nearest(b->positions, {2.0f, 0.0f, 0.0f}, &d2);          // floor behind the wall
    REQUIRE(d0 < 0.1f);
    REQUIRE(d1 < 0.1f);
    REQUIRE(d2 < 0.1f);
    CHECK((marks[in_view] & kMarkSpecular) != 0);
    CHECK((marks[predicted] & kMarkSpecular) != 0);
    CHECK(marks[occluded] == 0);
    CHECK((marks[in_view] & kMarkDiffuse) == 0);   // lights still: diffuse is up to date

    // Without the predicted pose the texel behind the camera is not marked.
    b->baker->run_frame(plan, {now});
    CHECK(b->baker->marker().read_markmap()[predicted] == 0);
    std::size_t marked = 0;
    for (std::uint8_t m : marks) marked += m != 0;
    std::cout << "marked " << marked << " of " << b->stats.valid_texels << " valid texels\n";
}

TEST_CASE("marking keeps its depth maps for cameras that stay within a fraction of a pixel", "[vrlm][mark]") {
    // Two bakers of one scene, one drawing every camera's depth map in every
    // run (reuse_pixels 0): the same camera sets must give the same marks,
    // while the first draws only the maps it has not kept.
    Material white;
    white.base_color = glm::vec4(0.7f, 0.7f, 0.7f, 1.0f);
    const Mesh wall = MeshBuilder("wall", 0).box({-0.1f, 0, -4}, {0.1f, 2.5f, 4}, 0.0f, false).build();
    MarkerOptions every_run;
    every_run.reuse_pixels = 0.0f;
    auto kept = bake_floor_with_wall({white}, wall, 64);
    auto drawn = bake_floor_with_wall({white}, wall, 64, every_run);

    const float fov = glm::radians(60.0f);
    const CameraPose now = pose_looking_at(0.0, {-3, 1, 0}, {0, 0.5f, 0}, fov, 1.5f);
    const CameraPose later = pose_looking_at(0.066, {-3, 1, 0}, {-3.5f, 0.0f, 3.0f}, fov, 1.5f);
    CameraPose nudged = now;   // 0.1 mm: under a quarter of the depth bias (0.2 % of the radius)
    nudged.position.z += 1e-4f;
    CameraPose moved = now;    // 0.5 m
    moved.position.z += 0.5f;
    FramePlan plan;
    plan.strategy = Strategy::CameraOnly;
    plan.mark_visible = true;
    plan.visible_specular = true;

    struct Step {
        std::vector<CameraPose> cameras;
        std::size_t drawn, reused;   // by the baker that keeps its maps
        bool same_maps;              // its maps were drawn for exactly these cameras
    };
    const std::vector<Step> steps = {
        {{now, now, later}, 2, 1, true},   // the repeated camera draws once
        {{now, later}, 0, 2, true},        // a camera that stood still, and the prediction come true
        {{nudged, later}, 0, 2, false},
        {{moved}, 1, 0, true},
        {{later, now}, 0, 2, true},        // still kept: maps of the last two runs and more
    };
    for (std::size_t i = 0; i < steps.size(); ++i) {
        CAPTURE(i);
        kept->baker->run_frame(plan, steps[i].cameras);
        drawn->baker->run_frame(plan, steps[i].cameras);
        CHECK(kept->baker->marker().depth_maps_drawn() == steps[i].drawn);
        CHECK(kept->baker->marker().depth_maps_reused() == steps[i].reused);
        CHECK(drawn->baker->marker().depth_maps_drawn() == steps[i].cameras.size());
        const std::vector<std::uint8_t> a = kept->baker->marker().read_markmap();
        const std::vector<std::uint8_t> b = drawn->baker->marker().read_markmap();
        std::size_t differ = 0, marked = 0;
        for (std::size_t t = 0; t < a.size(); ++t) {
            differ += a[t] != b[t];
            marked += b[t] != 0;
        }
        CHECK(marked > 0);
        if (steps[i].same_maps) CHECK(differ == 0);
        else CHECK(differ <= marked / 1000);   // a nudge under a pixel flips at most a texel at a map's edge
    }

    // New geometry (a full frame rebuilds the TSG) draws its maps again.
    FramePlan full;
    full.strategy = Strategy::Full;
    full.trace_all = true;
    kept->baker->run_frame(full, {});
    kept->baker->run_frame(plan, {now});
    CHECK(kept->baker->marker().depth_maps_drawn() == 1);
}

TEST_CASE("marking visits only the tiles in a camera's frustum or the fill rows, with the same marks", "[vrlm][mark]") {
    // Two bakers of one scene, one visiting every surface texel
    // (cull_tiles false): every plan must give the same Markmap, the same
    // in-view texels and the same marked counts, while the first visits
    // fewer texels whenever the cameras see part of the scene.
    Material white;
    white.base_color = glm::vec4(0.7f, 0.7f, 0.7f, 1.0f);
    const Mesh wall = MeshBuilder("wall", 0).box({-0.1f, 0, -4}, {0.1f, 2.5f, 4}, 0.0f, false).build();
    MarkerOptions every_tile;
    every_tile.cull_tiles = false;
    auto culled = bake_floor_with_wall({white}, wall, 64);
    auto all = bake_floor_with_wall({white}, wall, 64, every_tile);
    const std::size_t valid = all->baker->marker().valid_texels();

    const float fov = glm::radians(60.0f);
    const CameraPose now = pose_looking_at(0.0, {-3, 1, 0}, {0, 0.5f, 0}, fov, 1.5f);
    const CameraPose later = pose_looking_at(0.066, {-3, 1, 0}, {-3.5f, 0.0f, 3.0f}, fov, 1.5f);
    const CameraPose corner = pose_looking_at(0.1, {3.5f, 0.3f, 3.5f}, {4.0f, 0.0f, 4.0f}, glm::radians(30.0f), 1.5f);
    FramePlan camera_only;
    camera_only.strategy = Strategy::CameraOnly;
    camera_only.mark_visible = true;
    camera_only.visible_specular = true;
    FramePlan light = camera_only;   // a light change: visible stale texels and a band of fill rows
    light.strategy = Strategy::LightChange;
    light.stale_all = true;
    light.visible_diffuse = true;
    light.fill_row_begin = 8;
    light.fill_row_end = 21;
    FramePlan fill;                  // a fill frame without cameras
    fill.strategy = Strategy::Fill;
    fill.fill_row_begin = 21;
    fill.fill_row_end = 40;
    FramePlan full;
    full.strategy = Strategy::Full;
    full.trace_all = true;

    struct Step {
        FramePlan plan;
        std::vector<CameraPose> cameras;
        bool fewer;   // the culling baker visits fewer texels
    };
    const std::vector<Step> steps = {
        {camera_only, {now, later}, true},
        {camera_only, {corner}, true},   // a narrow view into a corner of the floor
        {light, {now}, true},
        {fill, {}, true},                // in view stays the last tested cameras'
        {full, {}, false},
    };
    for (std::size_t i = 0; i < steps.size(); ++i) {
        CAPTURE(i);
        const FrameStats a = culled->baker->run_frame(steps[i].plan, steps[i].cameras);
        const FrameStats b = all->baker->run_frame(steps[i].plan, steps[i].cameras);
        CHECK(a.marked > 0);
        CHECK(a.marked == b.marked);
        CHECK(a.marked_diffuse == b.marked_diffuse);
        CHECK(a.marked_specular == b.marked_specular);
        CHECK(culled->baker->marker().read_markmap() == all->baker->marker().read_markmap());
        CHECK(culled->baker->marker().read_in_view() == all->baker->marker().read_in_view());
        CHECK(all->baker->marker().texels_visited() == valid);
        const std::size_t visited = culled->baker->marker().texels_visited();
        CHECK(visited >= a.marked);
        if (steps[i].fewer) CHECK(visited < valid);
        else CHECK(visited == valid);
        std::cout << "step " << i << ": marked " << a.marked << ", visited " << visited << " of " << valid << "\n";
    }
}

TEST_CASE("marking sees through the back of a single-sided wall, as the viewers draw it", "[vrlm][mark]") {
    // A one-quad wall facing +x, away from the camera at x = -3: the clients
    // cull its back, so the floor behind it is in view, unless the wall's
    // material is double-sided.
    for (bool double_sided : {false, true}) {
        CAPTURE(double_sided);
        Material white;
        white.base_color = glm::vec4(0.7f, 0.7f, 0.7f, 1.0f);
        Material wall = white;
        wall.double_sided = double_sided;
        auto b = bake_floor_with_wall({white, wall},
                                      MeshBuilder("wall", 1).quad({0, 0, 4}, {0, 0, -4}, {0, 2.5f, -4}, {0, 2.5f, 4}).build(), 64);
        const CameraPose now = pose_looking_at(0.0, {-3, 1, 0}, {0, 0.5f, 0}, glm::radians(60.0f), 1.5f);
        FramePlan plan;
        plan.strategy = Strategy::CameraOnly;
        plan.mark_visible = true;
        plan.visible_specular = true;
        b->baker->run_frame(plan, {now});
        const std::vector<std::uint8_t> marks = b->baker->marker().read_markmap();
        float d0, d1;
        const std::size_t in_front = texel_nearest(b->positions, {-1.5f, 0.0f, 0.0f}, &d0);
        const std::size_t behind = texel_nearest(b->positions, {1.5f, 0.0f, 0.0f}, &d1);
        REQUIRE(d0 < 0.2f);
        REQUIRE(d1 < 0.2f);
        CHECK((marks[in_front] & kMarkSpecular) != 0);
        if (double_sided)
            CHECK(marks[behind] == 0);
        else
            CHECK((marks[behind] & kMarkSpecular) != 0);
    }
}

TEST_CASE("camera path with static lights keeps the full bake's diffuse", "[vrlm][correctness]") {
    BakeOptions o;
    o.lightmap = 128;
    o.voxels = 32;
    auto b = test::bake_scene(load_scene("builtin:cornell"), o);
    const FloatImage full = b->lightmap;
    UpdateScheduler scheduler({o.lightmap, 32});
    scheduler.plan({true, false, false});   // the bake was the Full frame
    DeadReckoning dr;
    for (int f = 0; f < 10; ++f) {
        const float x = -0.5f + 0.1f * f;
        dr.add(pose_looking_at(f / 30.0, {x, 1.0f, 3.5f}, {0, 1, 0}, glm::radians(40.0f), 1.33f));
        const auto predicted = dr.predict();
        const FrameStats stats = b->baker->run_frame(scheduler.plan({false, true, false}),
                                                     {dr.latest(), predicted[0], predicted[1]});
        CHECK(stats.strategy == Strategy::CameraOnly);
        CHECK(stats.marked_diffuse == 0);
        CHECK(stats.marked_specular > 0);
    }
    const FloatImage after = b->baker->read_lightmap();
    const double rgb = max_abs_difference(full, after, 0, 3);
    std::cout << "max |RGB difference| after a camera path: " << rgb << "\n";
    CHECK(rgb == 0.0);
    // An idle frame does no GI work at all.
    const FrameStats idle = b->baker->run_frame(scheduler.plan({}), {dr.latest()});
    CHECK(idle.strategy == Strategy::Idle);
    CHECK(idle.marked == 0);
    CHECK(idle.stages.empty());
}

TEST_CASE("a light change then a completed fill equals a fresh bake with the new light", "[vrlm][correctness]") {
    BakeOptions o;
    o.lightmap = 128;
    o.voxels = 32;
    Scene scene = load_scene("builtin:cornell");
    auto b = test::bake_scene(scene, o);
    const CameraPose camera = pose_looking_at(0.0, {0, 1, 3.9f}, {0, 1, 0}, glm::radians(39.3f), 1.33f);
    o.camera_position = camera.position;

    // Move the lamp and make it warmer; then let the fill finish.
    std::vector<Light> lights = b->scene.lights;
    lights[0].position = glm::vec3(0.4f, 1.9f, 0.3f);
    lights[0].color = glm::vec3(1.0f, 0.6f, 0.3f);
    b->lights->update(*b->gpu, lights);
    UpdateScheduler scheduler({o.lightmap, 40});
    scheduler.plan({true, false, false});
    FrameStats change = b->baker->run_frame(scheduler.plan({false, false, true}), {camera});
    CHECK(change.strategy == Strategy::LightChange);
    CHECK(change.marked_diffuse > 0);
    CHECK(b->baker->count_stale() > 0);
    int fill_frames = 0;
    while (scheduler.filling()) {
        const FrameStats f = b->baker->run_frame(scheduler.plan({}), {camera});
        CHECK(f.strategy == Strategy::Fill);
        ++fill_frames;
    }
    CHECK(b->baker->count_stale() == 0);
    const FloatImage updated = b->baker->read_lightmap();

    Scene moved = b->scene;
    moved.lights = lights;
    auto fresh = test::bake_scene(moved, o);
    const double rgb = max_abs_difference(updated, fresh->lightmap, 0, 3);
    double peak = 0.0;
    for (float v : fresh->lightmap.rgba) peak = std::max(peak, double(v));
    std::cout << "after a light change and " << fill_frames << " fill frames: max |RGB - fresh bake| = " << rgb
              << " (peak value " << peak << ")\n";
    CHECK(rgb <= 1e-3 * peak);
}

TEST_CASE("after a light change the scheduler feeds bounces back, one fill each", "[vrlm][scheduler]") {
    SchedulerOptions o;
    o.lightmap = 100;
    o.fill_rows_per_frame = 50;
    o.bounce_rounds = 2;
    UpdateScheduler s(o);
    s.plan({});
    FramePlan p = s.plan({false, false, true});
    CHECK(p.strategy == Strategy::LightChange);
    CHECK_FALSE(p.bounce_feedback);
    int fills = 0, rounds = 0;
    while (s.filling()) {
        p = s.plan({});
        REQUIRE(p.strategy == Strategy::Fill);
        ++fills;
        if (p.bounce_feedback) {
            ++rounds;
            CHECK(p.stale_all);
            CHECK(p.fill_row_begin == 0);   // each round sweeps the whole lightmap again
        }
        REQUIRE(fills < 100);
    }
    CHECK(rounds == 2);
    CHECK(fills == 6);   // 2 frames of fill for the first bounce, then 2 per fed-back bounce
    CHECK(s.plan({}).strategy == Strategy::Idle);
    // A new light change during the feedback starts over.
    s.plan({false, false, true});
    s.plan({});
    s.plan({});
    p = s.plan({false, false, true});
    CHECK(p.strategy == Strategy::LightChange);
    CHECK(s.filling());
    // Scene loads compute every bounce at once: no rounds follow.
    UpdateScheduler fresh(o);
    CHECK(fresh.plan({}).strategy == Strategy::Full);
    CHECK_FALSE(fresh.filling());
}

TEST_CASE("bounces fed back after a light change settle to a fresh multi-bounce bake", "[vrlm][correctness][bounces]") {
    BakeOptions o;
    o.lightmap = 128;
    o.voxels = 32;
    o.bounces = 3;
    Scene scene = load_scene("builtin:cornell");
    auto b = test::bake_scene(scene, o);
    const test::LampMove move = test::move_cornell_lamp(*b);
    const CameraPose& camera = move.camera;
    const std::vector<Light>& lights = move.lights;
    o.camera_position = camera.position;
    UpdateScheduler scheduler({o.lightmap, 64, o.bounces - 1});
    scheduler.plan({true, false, false});
    b->baker->run_frame(scheduler.plan({false, false, true}), {camera});
    const FloatImage first = b->baker->read_lightmap();
    int frames = 0;
    while (scheduler.filling()) {
        b->baker->run_frame(scheduler.plan({}), {camera});
        ++frames;
    }
    const FloatImage settled = b->baker->read_lightmap();
    Scene moved = b->scene;
    moved.lights = lights;
    auto fresh = test::bake_scene(moved, o);
    double peak = 0.0, first_sum = 0.0, settled_sum = 0.0;
    for (std::size_t i = 0; i < settled.rgba.size(); i += 4) {
        peak = std::max(peak, double(fresh->lightmap.rgba[i + 1]));
        first_sum += first.rgba[i + 1];
        settled_sum += settled.rgba[i + 1];
    }
    const double rgb = max_abs_difference(settled, fresh->lightmap, 0, 3);
    std::cout << "bounce feedback: " << frames << " frames after the light change; green sum first frame "
              << first_sum << ", settled " << settled_sum << "; max |RGB - fresh 3-bounce bake| = " << rgb
              << " (peak " << peak << ")\n";
    CHECK(settled_sum > 1.2 * first_sum);   // the bounces arrived
    CHECK(rgb <= 2e-3 * peak);              // and they are the bake's bounces
}
