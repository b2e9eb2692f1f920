// Directional specular (SpecularMode::Directional, docs/gi.md): the
// view-independent gradient u the diffuse cones give every texel (anchored at
// the luminance of RGB), and the scheduler that no longer needs the eye.
#include "engine/scene_loader.h"
#include "gi/cone_tracer.h"
#include "gi/lightmap_error.h"
#include "gi/update_scheduler.h"
#include "streaming/lightmap_codec.h"
#include "tests/gi_fixture.h"

#include <catch2/catch.hpp>

#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>

using namespace lc;

namespace {

// The shader's fit (shaders/gi/cone_trace.glsl) on given cone luminances:
// u, and the value at the anchor 2n/3 into `at_anchor`.
glm::vec3 fit_gradient(const std::vector<glm::vec4>& cones, const std::vector<float>& y, float* at_anchor) {
    float solid = 0, lum = 0;
    glm::vec3 lum_dir(0.0f), dir_sum(0.0f);
    for (std::size_t i = 0; i < cones.size(); ++i) {
        const glm::vec3 centred = glm::vec3(cones[i]) - glm::vec3(0, 0, 0.5f);
        solid += cones[i].w;
        lum += cones[i].w * y[i];
        lum_dir += cones[i].w * y[i] * centred;
        dir_sum += cones[i].w * centred;
    }
    const float mean = lum / solid;
    const glm::vec3 gradient = directional_fit_matrix(cones) * ((lum_dir - mean * dir_sum) / solid);
    *at_anchor = std::max(mean + glm::dot(gradient, glm::vec3(0, 0, 1.0f / 6.0f) - dir_sum / solid), 0.25f * mean);
    return gradient / *at_anchor;
}

// The diffuse part's estimate from the same cone luminances: cosine-weighted
// (shaders/gi/cone_trace.glsl), i.e. the luminance of the lightmap's RGB.
float diffuse_estimate(const std::vector<glm::vec4>& cones, const std::vector<float>& y) {
    float sum = 0, weight = 0;
    for (std::size_t i = 0; i < cones.size(); ++i) {
        const float w = cones[i].w * std::max(cones[i].z, 0.0f);
        sum += w * y[i];
        weight += w;
    }
    return sum / weight;
}

BakeOptions directional_options(int lightmap, int voxels) {
    BakeOptions o = test::bake_options(lightmap, voxels, {0.0f, 1.0f, 3.9f});
    o.specular = SpecularMode::Directional;
    return o;
}

}  // namespace

TEST_CASE("the directional fit recovers a linear luminance field from the cone samples", "[directional]") {
    for (int count : {6, 12, 32}) {
        const std::vector<glm::vec4> cones = diffuse_cone_set(count);
        const glm::vec3 u(0.4f, -0.7f, 0.3f);
        const float mean_y = 2.0f;
        std::vector<float> y;
        // A field linear in the direction, Y(w) = Y (1 + u.(w - 2n/3)),
        // sampled exactly at the cones: the fit gives u back (up to the ridge).
        for (const glm::vec4& c : cones) y.push_back(mean_y * (1.0f + glm::dot(u, glm::vec3(c) - glm::vec3(0, 0, 2.0f / 3.0f))));
        float fitted_y = 0;
        const glm::vec3 g = fit_gradient(cones, y, &fitted_y);
        INFO(count << " cones: fitted u = " << g.x << ", " << g.y << ", " << g.z << ", Y " << fitted_y);
        CHECK(glm::length(g - u) < 0.02f * glm::length(u));
        CHECK(fitted_y == Approx(mean_y).epsilon(0.01));
        // The clients anchor the model at the luminance of RGB instead of the
        // fit's own value: the diffuse cones' cosine-weighted mean of a linear
        // field is its value at their mean direction, about 2n/3.
        CHECK(diffuse_estimate(cones, y) == Approx(mean_y).epsilon(0.03));
        // A uniform field has no gradient.
        const glm::vec3 flat = fit_gradient(cones, std::vector<float>(cones.size(), 3.0f), &fitted_y);
        CHECK(glm::length(flat) < 1e-5f);
        CHECK(fitted_y == Approx(3.0f));
    }
}

TEST_CASE("directional codes: 128 is exactly no gradient, the range clamps, NaN is zero", "[directional][codec]") {
    CHECK(direction_code(0.0f) == 128);
    CHECK(direction_value(128) == 0.0f);
    CHECK(direction_code(kDirectionRange) == 255);
    CHECK(direction_code(-kDirectionRange) == 1);
    CHECK(direction_code(100.0f) == 255);
    CHECK(direction_code(std::nanf("")) == 128);
    for (float u : {-3.3f, -1.0f, -0.02f, 0.5f, 2.7f}) CHECK(std::abs(direction_value(direction_code(u)) - u) <= 0.5f * kDirectionRange / 127.0f);
}

TEST_CASE("the directional_l1 frame: RGB | u at the view layout's size, A taken from RGB", "[directional][codec]") {
    const int n = 16;
    FloatImage lm, dir;
    lm.width = lm.height = dir.width = dir.height = n;
    lm.rgba.resize(std::size_t(n) * n * 4);
    dir.rgba.resize(lm.rgba.size());
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            float* t = lm.at(x, y);
            t[0] = 0.1f + 0.05f * x, t[1] = 0.2f + 0.03f * y, t[2] = 0.05f * (x + y), t[3] = 7.0f;   // A: not sent
            float* u = dir.at(x, y);
            u[0] = -3.9f + 0.5f * x, u[1] = 0.25f * (y - 8), u[2] = x == y ? 9.0f : -0.01f * x;   // 9: clamps to 4
        }
    const ToneCurve curve{2.0f, 16.0f};
    const ByteImage frame = pack_lightmap(lm, curve, &dir);
    REQUIRE(frame.width == 2 * n);
    REQUIRE(frame.height == n);
    FloatImage u_back;
    const FloatImage back = unpack_lightmap(frame, curve, &u_back);
    const ByteImage view_frame = pack_lightmap(lm, curve);
    const float step = kDirectionRange / 127.0f;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            for (int c = 0; c < 3; ++c) {
                // The left half is the view layout's, byte for byte.
                REQUIRE(frame.rgba[(std::size_t(y) * 2 * n + x) * 4 + c] == view_frame.rgba[(std::size_t(y) * 2 * n + x) * 4 + c]);
                const float want = std::clamp(dir.at(x, y)[c], -kDirectionRange, kDirectionRange);
                REQUIRE(std::abs(u_back.at(x, y)[c] - want) <= 0.5f * step + 1e-6f);
            }
            const float* t = back.at(x, y);
            CHECK(t[3] == Approx(0.2126f * t[0] + 0.7152f * t[1] + 0.0722f * t[2]));
        }
    // A layout mismatch is refused: the encoder of one layout takes no image of the other.
    LightmapEncoder view_encoder(n, {}, curve), directional_encoder(n, {}, curve, FrameLayout::DirectionalL1);
    CHECK_THROWS_AS(view_encoder.encode(lm, &dir, true), std::runtime_error);
    CHECK_THROWS_AS(directional_encoder.encode(lm, true), std::runtime_error);
    CHECK(directional_encoder.frame_height() == n);
}

TEST_CASE("without the eye the scheduler never marks specular; a camera move computes only stale visible texels",
          "[directional][scheduler]") {
    SchedulerOptions o;
    o.lightmap = 100;
    o.fill_rows_per_frame = 50;
    o.view_specular = false;
    UpdateScheduler s(o);
    CHECK(s.plan({}).strategy == Strategy::Full);
    // The lightmap is complete: nothing is stale, so a camera move does nothing at all.
    FramePlan p = s.plan({false, true, false});
    CHECK(p.strategy == Strategy::CameraOnly);
    CHECK_FALSE(p.mark_visible);
    CHECK_FALSE(p.visible_specular);
    CHECK_FALSE(p.visible_diffuse);
    // View specular marks and retraces what is in view on the same frame.
    o.view_specular = true;
    UpdateScheduler view(o);
    view.plan({});
    const FramePlan v = view.plan({false, true, false});
    CHECK(v.mark_visible);
    CHECK(v.visible_specular);
    p = s.plan({false, false, true});
    CHECK(p.strategy == Strategy::LightChange);
    CHECK_FALSE(p.visible_specular);
    p = s.plan({false, true, false});
    CHECK(p.strategy == Strategy::Fill);
    CHECK_FALSE(p.visible_specular);
    CHECK(p.visible_diffuse);
}

// A closed box whose walls all emit the same radiance and reflect nothing:
// every direction sees that radiance, so the anchor (the luminance of RGB,
// which A repeats) is it and the gradient vanishes (emission through the
// voxels: no area lights).
TEST_CASE("furnace: uniform incident light gives the anchor = its luminance and no gradient", "[directional][gi]") {
    const glm::vec3 le(0.5f, 0.5f, 0.5f);
    BakeOptions o = directional_options(32, 32);
    o.area_lights = 0;
    o.bounces = 1;
    o.direction_smoothing = 0;   // the cones' own fit (smoothing would pull in the corners' texels)
    auto b = test::bake_scene(test::furnace_box(0.0f, le), o);
    const FloatImage dir = b->baker->read_texture(b->baker->direction());
    const FloatImage normals = test::read_texture(b->baker->tsg().normal(), 32);
    double sum_a = 0, sum_normal = 0, sum_tangent = 0, max_u = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < b->positions.rgba.size(); i += 4) {
        if (b->positions.rgba[i + 3] <= 0.0f) continue;
        const glm::vec3 p(b->positions.rgba[i], b->positions.rgba[i + 1], b->positions.rgba[i + 2]);
        // Away from edges and corners, where cones start next to another wall.
        const glm::vec3 c = p - glm::vec3(0, 1, 0);
        const int near_walls = (std::abs(c.x) > 0.7f) + (std::abs(c.y) > 0.7f) + (std::abs(c.z) > 0.7f);
        if (near_walls > 1) continue;
        const glm::vec3 u(dir.rgba[i], dir.rgba[i + 1], dir.rgba[i + 2]);
        const glm::vec3 normal = glm::normalize(glm::vec3(normals.rgba[i], normals.rgba[i + 1], normals.rgba[i + 2]));
        sum_a += b->lightmap.rgba[i + 3];
        sum_normal += glm::dot(u, normal);
        sum_tangent += glm::length(u - glm::dot(u, normal) * normal);
        max_u = std::max(max_u, double(glm::length(u)));
        ++n;
    }
    REQUIRE(n > 100);
    const double mean_a = sum_a / n, mean_normal = sum_normal / n, mean_tangent = sum_tangent / n;
    std::cout << "furnace (radiance " << le.g << "): mean A " << mean_a << ", u along the normal " << mean_normal
              << ", across it " << mean_tangent << ", max |u| " << max_u << " over " << n << " texels\n";
    CHECK(mean_a == Approx(le.g).epsilon(0.15));
    // Across the normal the field is symmetric: no gradient. Along it the
    // cone tracer itself is not uniform (its cones near the horizon gather
    // less; measured about +0.26, docs/gi.md), so that part is reported only.
    CHECK(mean_tangent < 0.1);
}

TEST_CASE("Cornell box: the diffuse part is the view mode's, and the gradient points at the lit floor", "[directional][gi]") {
    auto view = test::bake_scene(load_scene("builtin:cornell"), test::bake_options(64, 32, {0.0f, 1.0f, 3.9f}));
    auto directional = test::bake_scene(load_scene("builtin:cornell"), directional_options(64, 32));
    const FloatImage dir = directional->baker->read_texture(directional->baker->direction());
    REQUIRE(view->baker->direction() == 0);
    std::size_t differ = 0, back_low = 0, points_down = 0;
    for (std::size_t i = 0; i < view->lightmap.rgba.size(); i += 4) {
        for (int c = 0; c < 3; ++c) differ += view->lightmap.rgba[i + c] != directional->lightmap.rgba[i + c];
        if (directional->positions.rgba[i + 3] <= 0.0f) continue;
        const glm::vec3 p(directional->positions.rgba[i], directional->positions.rgba[i + 1], directional->positions.rgba[i + 2]);
        // The lower back wall: the spot-lit floor below, the ceiling (indirect light only) above.
        // Right of the tall block (its shadow and its own faces are elsewhere).
        if (p.z > -0.98f || p.y > 0.6f || p.y < 0.05f || p.x < 0.1f || p.x > 0.9f) continue;
        ++back_low;
        points_down += dir.rgba[i + 1] < 0.0f;
    }
    CHECK(differ == 0);   // the same cones, the same diffuse
    REQUIRE(back_low > 20);
    std::cout << "lower back wall: u points down at " << points_down << " of " << back_low << " texels\n";
    CHECK(points_down > 0.9 * back_low);
}

// The smoothing (shaders/direction_smooth.comp) against the cones' own u from
// a bake without it: a texel gets a mean of its 3x3 window's u on its own
// surface (within their range); where the window reaches another surface
// (a wall beside the floor in the atlas, a block's side) that surface does
// not count; and the texel-to-texel jumps shrink.
TEST_CASE("directional smoothing: a mean over the texel's own surface, never across surfaces", "[directional][gi]") {
    const int n = 64;
    BakeOptions raw_options = directional_options(n, 32), smooth_options = raw_options;
    raw_options.direction_smoothing = 0;
    smooth_options.direction_smoothing = 1;
    auto raw = test::bake_scene(load_scene("builtin:cornell"), raw_options);
    auto smooth = test::bake_scene(load_scene("builtin:cornell"), smooth_options);
    CHECK(raw->lightmap.rgba == smooth->lightmap.rgba);   // RGB and A do not depend on it
    const FloatImage u_raw = raw->baker->read_texture(raw->baker->direction());
    const FloatImage u_smooth = smooth->baker->read_texture(smooth->baker->direction());
    const FloatImage normals = test::read_texture(raw->baker->tsg().normal(), n);
    const FloatImage buried = test::read_texture(raw->baker->buried(), n);
    auto usable = [&](int x, int y) {
        const std::size_t i = (std::size_t(y) * n + x) * 4;
        return raw->positions.rgba[i + 3] > 0.0f && buried.rgba[i] < 0.5f;
    };
    auto normal = [&](int x, int y) { return glm::normalize(glm::make_vec3(normals.at(x, y))); };
    std::size_t interior = 0, bordering = 0, nearer_own = 0;
    double jumps_raw = 0, jumps_smooth = 0;
    for (int y = 1; y + 1 < n; ++y)
        for (int x = 1; x + 1 < n; ++x) {
            if (!usable(x, y)) continue;
            const glm::vec3 nt = normal(x, y);
            glm::vec3 own_mean(0.0f), all_mean(0.0f), lo(1e9f), hi(-1e9f);
            int own = 0, other = 0, between = 0;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    if (!usable(x + dx, y + dy)) continue;
                    const glm::vec3 u = glm::make_vec3(u_raw.at(x + dx, y + dy));
                    const float d = glm::dot(nt, normal(x + dx, y + dy));
                    all_mean += u;
                    if (d > 0.999f) {
                        own_mean += u;
                        lo = glm::min(lo, u);
                        hi = glm::max(hi, u);
                        ++own;
                    } else if (d < 0.5f) {
                        ++other;
                    } else {
                        ++between;
                    }
                }
            if (between > 0) continue;   // a curved patch: the rule in between is the shader's
            own_mean /= float(own);
            all_mean /= float(own + other);
            const glm::vec3 got = glm::make_vec3(u_smooth.at(x, y));
            INFO("texel " << x << "," << y << ": " << own << " on its surface, " << other << " on another");
            // Half floats: about 1e-3 relative, on |u| up to 4.
            const glm::vec3 tol(0.01f + 2e-3f * glm::length(hi));
            CHECK(glm::all(glm::greaterThanEqual(got, lo - tol)));
            CHECK(glm::all(glm::lessThanEqual(got, hi + tol)));
            if (other > 0 && glm::length(all_mean - own_mean) > 0.2f) {
                ++bordering;
                nearer_own += glm::length(got - own_mean) < glm::length(got - all_mean);
            }
            if (own == 9) {
                ++interior;
                jumps_raw += glm::length(glm::make_vec3(u_raw.at(x + 1, y)) - glm::make_vec3(u_raw.at(x, y)));
                jumps_smooth += glm::length(glm::make_vec3(u_smooth.at(x + 1, y)) - got);
            }
        }
    std::cout << "smoothing: " << interior << " interior texels; mean jump to the right neighbour " << jumps_raw / interior
              << " -> " << jumps_smooth / interior << "; nearer the own surface's mean at " << nearer_own << " of "
              << bordering << " texels next to another surface\n";
    REQUIRE(interior > 500);
    REQUIRE(bordering > 10);
    CHECK(nearer_own == bordering);
    CHECK(jumps_smooth < 0.7 * jumps_raw);
}

// The smoothing of a fill frame redoes only the texels around those it
// traced (a list-driven pass): after a light change and a completed fill,
// the gradient must be a fresh bake's with the new light, texel for texel.
TEST_CASE("directional: a light change then a completed fill gives a fresh bake's gradient", "[directional][vrlm][correctness]") {
    const int n = 128;
    BakeOptions o = directional_options(n, 32);
    Scene scene = load_scene("builtin:cornell");
    auto b = test::bake_scene(scene, o);
    const test::LampMove move = test::move_cornell_lamp(*b);
    const CameraPose& camera = move.camera;
    o.camera_position = camera.position;
    SchedulerOptions so;
    so.lightmap = n;
    so.fill_rows_per_frame = 4;   // at most 512 texels a frame: the smoothing follows the list
    so.view_specular = false;
    UpdateScheduler scheduler(so);
    scheduler.plan({true, false, false});
    b->baker->run_frame(scheduler.plan({false, false, true}), {camera}, false);
    int listed_frames = 0;
    while (scheduler.filling()) {
        const FrameStats f = b->baker->run_frame(scheduler.plan({}), {camera}, false);
        listed_frames += f.marked > 0 && f.marked * 9 < std::size_t(n) * n;
    }
    CHECK(b->baker->count_stale() == 0);
    const FloatImage updated = b->baker->read_texture(b->baker->direction());

    Scene moved = b->scene;
    moved.lights = move.lights;
    auto fresh = test::bake_scene(moved, o);
    const FloatImage expected = fresh->baker->read_texture(fresh->baker->direction());
    double worst = 0.0;
    for (std::size_t i = 0; i < expected.rgba.size(); i += 4)
        for (int c = 0; c < 3; ++c) worst = std::max(worst, double(std::abs(updated.rgba[i + c] - expected.rgba[i + c])));
    std::cout << "directional after a light change: " << listed_frames << " fill frames smoothed from the list; max |u - fresh bake| = "
              << worst << "\n";
    CHECK(listed_frames > 10);
    CHECK(worst <= 1e-3);
}

TEST_CASE("direction error: the gradient's difference along and across the normal, and in the client's specular", "[directional]") {
    // Four texels of a 2 x 2 map, normals +y; reference u = (0.5, 0.3, -0.2), anchor luminance 1.
    FloatImage reference, anchor, same, offset, zero;
    for (FloatImage* img : {&reference, &anchor, &same, &offset, &zero}) {
        img->width = img->height = 2;
        img->rgba.assign(16, 0.0f);
    }
    std::vector<DirectionTexel> texels;
    for (int i = 0; i < 4; ++i) {
        texels.push_back({i % 2, i / 2, glm::vec3(0.0f, 1.0f, 0.0f)});
        const glm::vec3 u(0.5f, 0.3f, -0.2f);
        for (int c = 0; c < 3; ++c) {
            reference.rgba[4 * i + c] = same.rgba[4 * i + c] = u[c];
            offset.rgba[4 * i + c] = u[c] + (c == 1 ? 0.4f : 0.0f);
            anchor.rgba[4 * i + c] = 1.0f;
        }
    }
    std::vector<std::uint8_t> mask(4, 1);
    const DirectionError none = direction_error(same, reference, anchor, mask, texels);
    CHECK(none.compared == 4);
    CHECK(none.along_rms == 0.0);
    CHECK(none.across_rms == 0.0);
    CHECK(none.specular_relative_rmse == 0.0);
    CHECK(none.no_gradient_relative_rmse > 0.1);
    const DirectionError along = direction_error(offset, reference, anchor, mask, texels);
    CHECK(along.along_rms == Approx(0.4).epsilon(1e-5));
    CHECK(along.along_bias == Approx(0.4).epsilon(1e-5));
    CHECK(along.across_rms == Approx(0.0).margin(1e-6));
    CHECK(along.specular_relative_rmse > 0.0);
    // u = 0 as the test is the no-gradient figure itself.
    const DirectionError flat = direction_error(zero, reference, anchor, mask, texels);
    CHECK(flat.specular_relative_rmse == Approx(flat.no_gradient_relative_rmse));
    // Masked-out texels are not compared.
    mask[0] = 0;
    CHECK(direction_error(offset, reference, anchor, mask, texels).compared == 3);
}
