// Emissive surfaces as area lights (gi/area_lights.h, gi/area_light_set.h,
// shaders/gi/area_light.glsl). The expected values are closed forms of the
// irradiance of a rectangle or disc and the path-traced reference, not
// earlier outputs; each test prints what it measures.
#include "apps/common/scene_setup.h"
#include "engine/atlas.h"
#include "engine/mesh_builder.h"
#include "gi/area_lights.h"
#include "gi/reference_tracer.h"
#include "tests/gi_fixture.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <iostream>

using namespace lc;

namespace {

constexpr double kPi = 3.14159265358979;

// Form factor from a point to a rectangle [0, x] x [0, y] in a parallel plane
// at height h, the point below the rectangle's corner (Howell's catalogue,
// C-11); odd in x and in y, so signed corners add up any rectangle.
double corner_form_factor(double x, double y, double h) {
    const double X = x / h, Y = y / h;
    const double a = std::sqrt(1.0 + X * X), b = std::sqrt(1.0 + Y * Y);
    return (X / a * std::atan(Y / a) + Y / b * std::atan(X / b)) / (2.0 * kPi);
}

// Irradiance at (px, pz) on a floor facing up from a rectangle
// [x0, x1] x [z0, z1] of radiance L facing down at height h above it.
double rectangle_irradiance(double L, double x0, double x1, double z0, double z1, double h, double px, double pz) {
    x0 -= px, x1 -= px, z0 -= pz, z1 -= pz;
    const double f = corner_form_factor(x1, z1, h) - corner_form_factor(x0, z1, h) - corner_form_factor(x1, z0, h) +
                     corner_form_factor(x0, z0, h);
    return kPi * L * f;
}

Material diffuse(float albedo, glm::vec3 emission = glm::vec3(0.0f)) {
    Material m;
    m.base_color = glm::vec4(glm::vec3(albedo), 1.0f);
    m.emissive = emission;
    return m;
}

// A square emitter [-a, a]^2 at height h facing down.
Mesh ceiling_emitter(const std::string& name, float a, float h, int material, int divisions = 1) {
    return MeshBuilder(name, material).quad({-a, h, a}, {-a, h, -a}, {a, h, -a}, {a, h, a}, divisions).build();
}

Mesh floor_quad(float half, int material) {
    return MeshBuilder("floor", material).quad({-half, 0, half}, {half, 0, half}, {half, 0, -half}, {-half, 0, -half}, 4).build();
}

BakeOptions small_bake(int lightmap, int voxels) {
    return test::bake_options(lightmap, voxels, glm::vec3(0.0f, 1.0f, 3.0f));
}

// Texels of a baked floor (y ~ 0, validity 1), as (position, RGB * pi = irradiance).
template <class F>
void for_floor_texels(const test::BakedScene& b, F f) {
    for (std::size_t i = 0; i < b.positions.rgba.size(); i += 4) {
        if (b.positions.rgba[i + 3] < 1.0f) continue;
        const glm::vec3 p(b.positions.rgba[i], b.positions.rgba[i + 1], b.positions.rgba[i + 2]);
        if (std::abs(p.y) > 1e-3f) continue;
        f(p, kPi * double(b.lightmap.rgba[i + 1]));
    }
}

}  // namespace

TEST_CASE("polygon irradiance: the CPU formula against closed forms", "[gi][area]") {
    const glm::vec3 L(2.0f, 1.0f, 0.5f);
    const float a = 0.5f;
    // A square facing down above the origin, on axis, at distances from 1/100 to 100 of its size.
    for (float h : {0.005f, 0.1f, 0.5f, 2.0f, 50.0f}) {
        const std::vector<glm::vec3> square = {{-a, h, a}, {-a, h, -a}, {a, h, -a}, {a, h, a}};
        const glm::vec3 e = polygon_irradiance(square, {0, -1, 0}, L, {0, 0, 0}, {0, 1, 0});
        const double expected = rectangle_irradiance(1.0, -a, a, -a, a, h, 0, 0);
        std::cout << "square 1x1 at h " << h << ": E/L " << e.g << " closed form " << expected << "\n";
        CHECK(e.g == Approx(expected).epsilon(1e-4));
        CHECK(e.r == Approx(2.0 * expected).epsilon(1e-4));
    }
    // Off axis: the point below a corner.
    {
        const std::vector<glm::vec3> rect = {{0, 1, 2}, {0, 1, 0}, {1, 1, 0}, {1, 1, 2}};
        const glm::vec3 e = polygon_irradiance(rect, {0, -1, 0}, glm::vec3(1.0f), {0, 0, 0}, {0, 1, 0});
        CHECK(e.g == Approx(kPi * corner_form_factor(1.0, 2.0, 1.0)).epsilon(1e-4));
    }
    // A disc of radius R as a 256-gon fan: E = pi L R^2 / (R^2 + h^2) (less
    // the inscribed polygon's missing area, 0.01 %).
    {
        const float R = 0.3f, h = 0.4f;
        AreaLight disc;
        disc.normal = {0, -1, 0};
        disc.radiance = glm::vec3(1.0f);
        const int n = 256;
        for (int i = 0; i < n; ++i) {
            const float t0 = 2.0f * float(kPi) * i / n, t1 = 2.0f * float(kPi) * (i + 1) / n;
            disc.triangles.insert(disc.triangles.end(), {{0, h, 0}, {R * std::cos(t1), h, R * std::sin(t1)},
                                                         {R * std::cos(t0), h, R * std::sin(t0)}});
        }
        const glm::vec3 e = area_light_irradiance(disc, {0, 0, 0}, {0, 1, 0});
        const double expected = kPi * R * R / (R * R + h * h);
        std::cout << "disc R " << R << " at h " << h << ": E/L " << e.g << " closed form " << expected << "\n";
        CHECK(e.g == Approx(expected).epsilon(2e-3));
    }
    // A receiver that sees the emitter across its horizon (a wall next to a
    // ceiling light): the formula clips the polygon; compare with direct
    // quadrature of L cos cos' / r^2 over the emitter.
    {
        const std::vector<glm::vec3> square = {{-a, 1, a}, {-a, 1, -a}, {a, 1, -a}, {a, 1, a}};
        const glm::vec3 p(0.2f, 0.6f, 0.0f), n = glm::normalize(glm::vec3(1.0f, 0.3f, 0.0f));
        const glm::vec3 e = polygon_irradiance(square, {0, -1, 0}, glm::vec3(1.0f), p, n);
        double sum = 0.0;
        const int k = 800;
        const double cell = (2.0 * a / k) * (2.0 * a / k);
        for (int i = 0; i < k; ++i)
            for (int j = 0; j < k; ++j) {
                const glm::dvec3 q(-a + (i + 0.5) * 2.0 * a / k, 1.0, -a + (j + 0.5) * 2.0 * a / k);
                const glm::dvec3 d = q - glm::dvec3(p);
                const double r2 = glm::dot(d, d);
                const glm::dvec3 l = d / std::sqrt(r2);
                sum += std::max(0.0, glm::dot(glm::dvec3(n), l)) * std::max(0.0, l.y) / r2 * cell;
            }
        std::cout << "tilted receiver across the horizon: E/L " << e.g << " quadrature " << sum << "\n";
        CHECK(e.g == Approx(sum).epsilon(1e-3));
    }
    // Behind the emitter: nothing.
    CHECK(polygon_irradiance({{-a, 1, a}, {-a, 1, -a}, {a, 1, -a}}, {0, -1, 0}, glm::vec3(1.0f), {0, 2, 0}, {0, -1, 0}).g == 0.0f);
}

TEST_CASE("area lights: emissive triangles grouped into connected coplanar clusters", "[gi][area]") {
    Scene scene;
    scene.materials = {diffuse(0.5f), diffuse(0.8f, {4, 4, 4}), diffuse(0.8f, {1, 0, 0})};
    scene.materials[2].double_sided = true;
    scene.meshes.push_back(floor_quad(1.0f, 0));
    scene.meshes.push_back(ceiling_emitter("panel", 0.25f, 1.9f, 1, 4));   // 32 triangles, one plane
    Mesh two = MeshBuilder("strips", 2).quad({-0.9f, 1.0f, 0.9f}, {-0.9f, 1.0f, 0.7f}, {-0.7f, 1.0f, 0.7f}, {-0.7f, 1.0f, 0.9f})
                   .quad({0.7f, 1.0f, 0.9f}, {0.7f, 1.0f, 0.7f}, {0.9f, 1.0f, 0.7f}, {0.9f, 1.0f, 0.9f}).build();
    scene.meshes.push_back(two);
    CHECK(scene_has_emission(scene));
    const AreaLightExtraction e = extract_area_lights(scene, 16);
    // The panel is one light; the two disjoint strips are two, each double-sided: four.
    REQUIRE(e.lights.size() == 5);
    CHECK(e.emissive_materials == 2);
    CHECK(e.analytic_materials == std::vector<std::uint8_t>{0, 1, 1});
    const AreaLight& panel = e.lights[0].material == 1 ? e.lights[0] : e.lights[4];
    CHECK(panel.area == Approx(0.25f));
    CHECK(panel.normal.y == Approx(-1.0f));
    CHECK(panel.centre.y == Approx(1.9f));
    CHECK(panel.triangles.size() == 32 * 3);
    // Too small a budget: a material is handled whole or left to the voxels.
    const AreaLightExtraction small = extract_area_lights(scene, 2);
    CHECK(small.lights.size() == 1);
    CHECK(small.analytic_materials == std::vector<std::uint8_t>{0, 1, 0});
    CHECK(small.skipped_materials == 1);
    CHECK(extract_area_lights(scene, 0).lights.empty());
}

TEST_CASE("default sun only for scenes with no punctual light and no emission", "[gi][area]") {
    Scene dark;
    dark.materials = {diffuse(0.5f)};
    dark.meshes.push_back(floor_quad(1.0f, 0));
    Scene emissive = dark;
    emissive.materials.push_back(diffuse(0.5f, {1, 1, 1}));
    emissive.meshes.push_back(ceiling_emitter("panel", 0.2f, 1.0f, 1));
    Scene lit = dark;
    lit.lights.push_back(Light{});

    CHECK_FALSE(scene_has_emission(dark));
    CHECK(add_default_sun_if_unlit(dark, "dark", false));
    CHECK(dark.lights.size() == 1);
    CHECK_FALSE(add_default_sun_if_unlit(emissive, "emissive", false));
    CHECK(emissive.lights.empty());
    CHECK_FALSE(add_default_sun_if_unlit(lit, "lit", false));
    CHECK(lit.lights.size() == 1);
    Scene dark2 = dark;
    dark2.lights.clear();
    CHECK_FALSE(add_default_sun_if_unlit(dark2, "dark, --no-default-light", true));
    CHECK(dark2.lights.empty());
}

// A 0.5 m square emitter (L = 4) 0.5 m above a 2 m floor: floor texels
// against the rectangle's closed form, and (the voxels no longer holding
// the emitter's emission) not twice it.
TEST_CASE("area light on the GPU: floor irradiance matches the closed form, no double counting", "[gi][area]") {
    const float a = 0.25f, h = 0.5f, L = 4.0f;
    Scene scene;
    scene.materials = {diffuse(0.5f), diffuse(0.5f, glm::vec3(L))};
    scene.meshes.push_back(floor_quad(1.0f, 0));
    scene.meshes.push_back(ceiling_emitter("emitter", a, h, 1));
    auto b = test::bake_scene(scene, small_bake(96, 64));
    REQUIRE(b->baker->area_lights().count() == 1);
    CHECK(b->stats.nan_texels == 0);

    double sum_measured = 0.0, sum_expected = 0.0, worst = 0.0;
    std::size_t n = 0;
    const double peak = rectangle_irradiance(L, -a, a, -a, a, h, 0, 0);
    for_floor_texels(*b, [&](glm::vec3 p, double measured) {
        const double expected = rectangle_irradiance(L, -a, a, -a, a, h, p.x, p.z);
        if (expected < 0.1 * peak) return;
        sum_measured += measured;
        sum_expected += expected;
        worst = std::max(worst, std::abs(measured / expected - 1.0));
        ++n;
    });
    const double ratio = sum_measured / sum_expected;
    std::cout << "area light floor: " << n << " texels, mean E measured/closed form " << ratio
              << ", worst texel " << worst << " (peak E " << peak << ")\n";
    REQUIRE(n > 500);
    // Half-float storage (0.05 %) and the cones, which see only unlit
    // emitter voxels and the floor's own plane: a few per cent.
    CHECK(ratio == Approx(1.0).epsilon(0.03));
    CHECK(worst < 0.06);

    // The old path (emission only in the voxels) for comparison: what the
    // cones alone make of the same emitter.
    BakeOptions voxels_only = small_bake(96, 64);
    voxels_only.area_lights = 0;
    auto old = test::bake_scene(scene, voxels_only);
    double sum_old = 0.0;
    for_floor_texels(*old, [&](glm::vec3 p, double measured) {
        if (rectangle_irradiance(L, -a, a, -a, a, h, p.x, p.z) >= 0.1 * peak) sum_old += measured;
    });
    std::cout << "same floor through the voxel cones only (--area-lights 0): measured/closed form "
              << sum_old / sum_expected << "\n";
}

// A black 0.6 m blocker halfway between the emitter and a black floor: no
// line from the floor's central 0.7 m square reaches the emitter, so the
// emitter's light there is 0; outside the shadow it is the closed form.
TEST_CASE("area light on the GPU: a blocker shadows the floor", "[gi][area]") {
    const float a = 0.25f, h = 0.5f, L = 4.0f;
    Scene scene;
    scene.materials = {diffuse(0.0f), diffuse(0.0f, glm::vec3(L))};
    scene.meshes.push_back(floor_quad(1.0f, 0));
    scene.meshes.push_back(ceiling_emitter("emitter", a, h, 1));
    scene.meshes.push_back(MeshBuilder("blocker", 0).box({-0.3f, 0.24f, -0.3f}, {0.3f, 0.26f, 0.3f}).build());
    auto b = test::bake_scene(scene, small_bake(96, 64));
    double shadow_sum = 0.0, shadow_free = 0.0, lit_measured = 0.0, lit_expected = 0.0;
    std::size_t shadow_n = 0, lit_n = 0;
    for_floor_texels(*b, [&](glm::vec3 p, double measured) {
        const double unoccluded = rectangle_irradiance(L, -a, a, -a, a, h, p.x, p.z);
        if (std::abs(p.x) < 0.3f && std::abs(p.z) < 0.3f) {
            shadow_sum += measured;
            shadow_free += unoccluded;
            ++shadow_n;
        } else if (std::max(std::abs(p.x), std::abs(p.z)) > 0.75f) {   // outside the penumbra (0.85) too
            lit_measured += measured;
            lit_expected += unoccluded;
            ++lit_n;
        }
    });
    const double shadow_ratio = shadow_sum / shadow_free;
    std::cout << "blocker: " << shadow_n << " umbra texels keep " << shadow_ratio << " of the unoccluded light; "
              << lit_n << " texels outside the shadow get " << lit_measured / lit_expected << " of it\n";
    REQUIRE(shadow_n > 100);
    CHECK(shadow_ratio < 0.02);
    CHECK(lit_measured / lit_expected == Approx(1.0).epsilon(0.05));
}

// A closed 2 m box (red and green side walls) lit only by a 0.5 m emissive
// ceiling quad: the VCT lightmap's mean against the path-traced reference.
TEST_CASE("emissive-lit Cornell-style box against the path-traced reference", "[gi][area][accuracy]") {
    const int size = 64;
    Scene scene;
    enum { kWhite, kRed, kGreen, kLamp };
    scene.materials = {diffuse(0.73f), diffuse(0.5f), diffuse(0.5f), diffuse(0.78f, glm::vec3(12.0f))};
    scene.materials[kRed].base_color = {0.63f, 0.065f, 0.05f, 1.0f};
    scene.materials[kGreen].base_color = {0.14f, 0.45f, 0.091f, 1.0f};
    const float w = 1.0f, H = 2.0f;
    scene.meshes.push_back(MeshBuilder("floor", kWhite).quad({-w, 0, w}, {w, 0, w}, {w, 0, -w}, {-w, 0, -w}, 2).build());
    scene.meshes.push_back(MeshBuilder("ceiling", kWhite).quad({-w, H, -w}, {w, H, -w}, {w, H, w}, {-w, H, w}, 2).build());
    scene.meshes.push_back(MeshBuilder("back", kWhite).quad({-w, 0, -w}, {w, 0, -w}, {w, H, -w}, {-w, H, -w}, 2).build());
    scene.meshes.push_back(MeshBuilder("front", kWhite).quad({w, 0, w}, {-w, 0, w}, {-w, H, w}, {w, H, w}, 2).build());
    scene.meshes.push_back(MeshBuilder("left", kRed).quad({-w, 0, w}, {-w, 0, -w}, {-w, H, -w}, {-w, H, w}, 2).build());
    scene.meshes.push_back(MeshBuilder("right", kGreen).quad({w, 0, -w}, {w, 0, w}, {w, H, w}, {w, H, -w}, 2).build());
    scene.meshes.push_back(MeshBuilder("block", kWhite).box({-0.5f, 0, -0.4f}, {0.0f, 0.6f, 0.1f}, 0.3f, false).build());
    scene.meshes.push_back(ceiling_emitter("lamp", 0.25f, H - 0.01f, kLamp));

    BakeOptions o = small_bake(size, 64);
    auto vct = test::bake_scene(scene, o);
    o.area_lights = 0;
    auto old = test::bake_scene(scene, o);
    ReferenceOptions ro;
    ro.lightmap = size;
    ro.spp = 64;
    ro.seed = 5;
    ro.max_bounces = 2;   // emitter -> wall -> texel: what one VCT bounce holds with an area light
    const ReferenceResult ref = trace_reference(vct->scene, ro);

    auto mean_over_valid = [&](const FloatImage& img) {
        double sum = 0.0;
        std::size_t n = 0;
        for (std::size_t i = 0; i < ref.valid.size(); ++i)
            if (ref.valid[i]) {
                sum += img.rgba[4 * i] * 0.2126 + img.rgba[4 * i + 1] * 0.7152 + img.rgba[4 * i + 2] * 0.0722;
                ++n;
            }
        return n ? sum / double(n) : 0.0;
    };
    const double m_ref = mean_over_valid(ref.lightmap), m_vct = mean_over_valid(vct->lightmap),
                 m_old = mean_over_valid(old->lightmap);
    std::cout << "emissive box: mean luminance VCT/reference " << m_vct / m_ref << " (voxel emission only: "
              << m_old / m_ref << "), reference mean " << m_ref << "\n";
    REQUIRE(m_ref > 0.0);
    CHECK(m_vct / m_ref == Approx(1.0).epsilon(0.25));
}

// Without emission nothing of the area-light path may touch the result:
// the same bytes with the area lights enabled (default) and disabled.
TEST_CASE("a scene without emission bakes bit-identically with area lights on and off", "[gi][area]") {
    Scene scene;
    scene.materials = {diffuse(0.6f)};
    scene.meshes.push_back(floor_quad(1.0f, 0));
    scene.meshes.push_back(MeshBuilder("block", 0).box({-0.3f, 0, -0.3f}, {0.3f, 0.5f, 0.3f}, 0.4f, false).build());
    Light lamp;
    lamp.type = LightType::Point;
    lamp.position = {0.4f, 1.2f, 0.2f};
    lamp.intensity = 2.0f;
    scene.lights.push_back(lamp);
    BakeOptions o = small_bake(64, 32);
    o.bounces = 2;
    auto on = test::bake_scene(scene, o);
    o.area_lights = 0;
    auto off = test::bake_scene(scene, o);
    CHECK(on->baker->area_lights().count() == 0);
    REQUIRE(on->lightmap.rgba.size() == off->lightmap.rgba.size());
    CHECK(std::memcmp(on->lightmap.rgba.data(), off->lightmap.rgba.data(), on->lightmap.rgba.size() * sizeof(float)) == 0);
}
