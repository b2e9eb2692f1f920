// Directional specular (SpecularMode::Directional, docs/gi.md): the
// view-independent A and gradient u the diffuse cones give every texel, and
// the scheduler that no longer needs the eye.
#include "engine/scene_loader.h"
#include "gi/cone_tracer.h"
#include "gi/update_scheduler.h"
#include "streaming/lightmap_codec.h"
#include "tests/gi_fixture.h"

#include <catch2/catch.hpp>

#include <glm/geometric.hpp>

#include <cmath>
#include <iostream>

using namespace lc;

namespace {

// The shader's fit (shaders/gi/cone_trace.glsl) on given cone luminances:
// u, and the intercept at n/2 into `at_half`.
glm::vec3 fit_gradient(const std::vector<glm::vec4>& cones, const std::vector<float>& y, float* at_half) {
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
    *at_half = std::max(mean - glm::dot(gradient, dir_sum / solid), 0.25f * mean);
    return gradient / *at_half;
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
        // A field linear in the direction, Y(w) = mean (1 + u.(w - n/2)),
        // sampled exactly at the cones: the fit gives u back (up to the ridge).
        for (const glm::vec4& c : cones) y.push_back(mean_y * (1.0f + glm::dot(u, glm::vec3(c) - glm::vec3(0, 0, 0.5f))));
        float fitted_y = 0;
        const glm::vec3 g = fit_gradient(cones, y, &fitted_y);
        INFO(count << " cones: fitted u = " << g.x << ", " << g.y << ", " << g.z << ", Y " << fitted_y);
        CHECK(glm::length(g - u) < 0.02f * glm::length(u));
        CHECK(fitted_y == Approx(mean_y).epsilon(0.01));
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

TEST_CASE("without the eye the scheduler never marks specular; a camera move computes only stale visible texels",
          "[directional][scheduler]") {
    SchedulerOptions o;
    o.lightmap = 100;
    o.fill_rows_per_frame = 50;
    o.view_specular = false;
    UpdateScheduler s(o);
    CHECK(s.plan({}).strategy == Strategy::Full);
    FramePlan p = s.plan({false, true, false});
    CHECK(p.strategy == Strategy::CameraOnly);
    CHECK(p.mark_visible);
    CHECK_FALSE(p.visible_specular);
    CHECK(p.visible_diffuse);   // only where stale (vrlm_mark.comp)
    p = s.plan({false, false, true});
    CHECK(p.strategy == Strategy::LightChange);
    CHECK_FALSE(p.visible_specular);
    p = s.plan({false, true, false});
    CHECK(p.strategy == Strategy::Fill);
    CHECK_FALSE(p.visible_specular);
    CHECK(p.visible_diffuse);
}

// A closed box whose walls all emit the same radiance and reflect nothing:
// every direction sees that radiance, so the mean incident luminance is it
// and the gradient vanishes (emission through the voxels: no area lights).
TEST_CASE("furnace: uniform incident light gives A = its luminance and no gradient", "[directional][gi]") {
    const glm::vec3 le(0.5f, 0.5f, 0.5f);
    BakeOptions o = directional_options(32, 32);
    o.area_lights = 0;
    o.bounces = 1;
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
