// The path-traced reference (gi/reference_tracer) and the lightmap error
// metric (gi/lightmap_error). Each test prints what it measures.
#include "apps/common/experiments.h"
#include "engine/atlas.h"
#include "engine/mesh_builder.h"
#include "engine/scene_loader.h"
#include "gi/lightmap_error.h"
#include "gi/reference_tracer.h"
#include "tests/gi_fixture.h"

#include <catch2/catch.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <vector>

using namespace lc;

namespace {

using test::atlased;

ReferenceOptions reference_options(int lightmap, int spp, int bounces = 16) {
    ReferenceOptions o;
    o.lightmap = lightmap;
    o.spp = spp;
    o.max_bounces = bounces;
    o.seed = 7;
    return o;
}

// Mean reference RGB over valid texels whose surface point satisfies `where`.
template <class Predicate>
glm::dvec3 mean_where(const Scene& scene, const ReferenceResult& r, Predicate where) {
    glm::dvec3 sum(0.0);
    std::size_t n = 0;
    for (const ReferenceTexel& t : reference_texels(scene, r.lightmap.width)) {
        if (!r.valid[std::size_t(t.y) * r.lightmap.width + t.x] || !where(t.position)) continue;
        const float* p = r.lightmap.at(t.x, t.y);
        sum += glm::dvec3(p[0], p[1], p[2]);
        ++n;
    }
    return n ? sum / double(n) : sum;
}

double luminance(const float* p) { return lightmap_luminance(p); }

}  // namespace

TEST_CASE("reference: furnace box, uniform emission and albedo, gives Le / (1 - albedo)", "[reference-gt]") {
    // Every wall emits Le and reflects rho: the radiance is Le / (1 - rho)
    // everywhere, so every texel's incoming radiance, i.e. its irradiance / pi,
    // is that too. The texel's own emission is outgoing, not counted.
    const float rho = 0.5f;
    const glm::vec3 le(0.2f, 0.3f, 0.4f);
    const Scene scene = test::furnace_box(rho, le);
    const ReferenceResult r = trace_reference(scene, reference_options(32, 128, 200));
    const glm::dvec3 expected = glm::dvec3(le) / (1.0 - rho);
    const double expected_y = 0.2126 * expected.r + 0.7152 * expected.g + 0.0722 * expected.b;

    REQUIRE(r.stats.valid_texels > 200);
    CHECK(r.stats.buried_texels == 0);
    glm::dvec3 sum(0.0);
    double se2 = 0.0;
    std::size_t within3 = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            const float* p = r.lightmap.at(x, y);
            if (!r.valid[std::size_t(y) * 32 + x]) {
                CHECK(p[3] == -1.0f);
                continue;
            }
            sum += glm::dvec3(p[0], p[1], p[2]);
            se2 += double(p[3]) * p[3];
            within3 += std::abs(luminance(p) - expected_y) <= 3.0 * p[3];
        }
    const double n = double(r.stats.valid_texels);
    const glm::dvec3 mean = sum / n;
    const double se_mean = std::sqrt(se2) / n;
    std::cout << "furnace: expected " << expected.r << " " << expected.g << " " << expected.b << ", mean " << mean.r << " "
              << mean.g << " " << mean.b << ", standard error of the mean " << se_mean << ", texels within 3 SE "
              << within3 / n << ", mean relative SE " << r.stats.mean_relative_std_error << "\n";
    // The noise is real (path lengths vary under Russian roulette) ...
    CHECK(r.stats.mean_std_error > 0.0);
    // ... and the estimate is unbiased: the mean within 4 of its standard errors,
    const double mean_y = 0.2126 * mean.r + 0.7152 * mean.g + 0.0722 * mean.b;
    CHECK(std::abs(mean_y - expected_y) < 4.0 * se_mean);
    for (int c = 0; c < 3; ++c) CHECK(mean[c] == Approx(expected[c]).epsilon(0.02));
    // and each texel's own error bar is honest (95 % inside 3 SE at least).
    CHECK(within3 / n > 0.95);
}

TEST_CASE("reference: the specular cap's truth, against closed forms (trace_specular_caps)", "[reference-gt][directional]") {
    ReferenceOptions o = reference_options(32, 256);
    // Furnace: every direction brings Le / (1 - rho), whatever the cap.
    {
        const float rho = 0.5f;
        const glm::vec3 le(0.2f, 0.3f, 0.4f);
        const Scene scene = test::furnace_box(rho, le);
        const double expected = (0.2126 * le.r + 0.7152 * le.g + 0.0722 * le.b) / (1.0 - rho);
        std::vector<SpecularCap> caps;
        for (int i = 0; i < 64; ++i) {   // floor points, tilted axes, narrow to wide caps
            const float a = 0.1f * i;
            caps.push_back({{0.8f * std::sin(a), 0.0f, 0.8f * std::cos(1.3f * a)}, {0, 1, 0},
                            glm::normalize(glm::vec3(std::cos(a), 1.5f, std::sin(a))), 0.05f + 0.015f * i});
        }
        o.max_bounces = 200;
        const std::vector<CapEstimate> est = trace_specular_caps(scene, caps, o);
        double sum = 0.0, se2 = 0.0;
        int within3 = 0;
        for (const CapEstimate& e : est) {
            sum += e.luminance;
            se2 += double(e.std_error) * e.std_error;
            within3 += std::abs(e.luminance - expected) <= 3.0 * e.std_error;
            CHECK(e.paths == 256);
        }
        const double mean = sum / est.size(), se_mean = std::sqrt(se2) / est.size();
        std::cout << "specular caps, furnace: expected " << expected << ", mean " << mean << " (SE " << se_mean
                  << "), within 3 SE " << within3 << " of " << est.size() << "\n";
        CHECK(std::abs(mean - expected) < 4.0 * se_mean);
        CHECK(within3 >= 58);   // 90 %: each cap's error bar is honest
        o.max_bounces = 16;
    }
    const glm::vec3 le(1.0f, 2.0f, 0.5f);
    const double le_y = 0.2126 * le.r + 0.7152 * le.g + 0.0722 * le.b;
    const Scene scene = test::one_wall_lit_box(le);
    const glm::vec3 floor(0.0f, 0.0f, 0.0f), up(0, 1, 0);
    // A narrow cap that meets the lamp only: Le exactly; one that meets a black
    // wall: 0; one wholly below the surface: no paths, 0.
    const std::vector<CapEstimate> exact = trace_specular_caps(
        scene, {{floor, up, glm::normalize(glm::vec3(1.0f, 0.3f, 0.0f)), 0.05f},
                {floor, up, glm::normalize(glm::vec3(-1.0f, 0.3f, 0.0f)), 0.05f},
                {floor + glm::vec3(0, 1, 0), up, glm::vec3(0, -1, 0), 0.05f}, {floor, glm::vec3(0.0f), up, 0.05f}},
        o);
    CHECK(exact[0].luminance == Approx(le_y).epsilon(1e-4));
    CHECK(exact[0].std_error == Approx(0.0).margin(1e-5));
    CHECK(exact[1].luminance == 0.0f);
    CHECK(exact[2].paths == 0);
    CHECK(exact[2].luminance == 0.0f);
    CHECK(exact[3].paths == 0);   // no surface
    // A 45-degree cap around the floor's normal: the lamp's share of the cap's
    // solid angle (uniform in cos theta and phi) by a midpoint rule.
    const int k = 1000;
    const double cos_max = std::cos(glm::quarter_pi<double>());
    double hits = 0.0;
    for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j) {
            const double z = 1.0 - (i + 0.5) / k * (1.0 - cos_max), r = std::sqrt(1.0 - z * z);
            const double phi = glm::two_pi<double>() * (j + 0.5) / k;
            const double dx = r * std::cos(phi), dz = r * std::sin(phi);
            // The ray reaches x = 0.99 before the ceiling (y = 2) and the side walls (|z| = 1).
            hits += dx > 0.0 && 0.99 / dx < 2.0 / z && 0.99 * std::abs(dz) / dx < 1.0;
        }
    const double expected = le_y * hits / (double(k) * k);
    o.spp = 1024;
    const std::vector<CapEstimate> wide = trace_specular_caps(scene, std::vector<SpecularCap>(8, {floor, up, up, 1.0f}), o);
    double sum = 0.0, se2 = 0.0;
    for (const CapEstimate& e : wide) sum += e.luminance, se2 += double(e.std_error) * e.std_error;
    const double mean = sum / wide.size(), se_mean = std::sqrt(se2) / wide.size();
    std::cout << "specular caps, one wall lit, 45-degree cap: quadrature " << expected << ", paths " << mean << " (SE "
              << se_mean << ")\n";
    CHECK(expected > 0.05 * le_y);
    CHECK(std::abs(mean - expected) < 4.0 * se_mean + 1e-3);
    // The same for a seed whatever the thread count.
    o.spp = 64;
    o.threads = 1;
    const std::vector<CapEstimate> one = trace_specular_caps(scene, std::vector<SpecularCap>(100, {floor, up, up, 1.0f}), o);
    o.threads = 2;
    const std::vector<CapEstimate> two = trace_specular_caps(scene, std::vector<SpecularCap>(100, {floor, up, up, 1.0f}), o);
    for (std::size_t i = 0; i < one.size(); ++i) CHECK(one[i].luminance == two[i].luminance);
}

TEST_CASE("reference: sunlit floor seen from a small patch above it (next-event estimation, units)", "[reference-gt]") {
    // A black 0.2 m patch 1 m above a 100 m grey floor lit straight down by a
    // sun of E0 lux: the floor's radiance is rho E0 / pi, so the patch's
    // irradiance / pi is that times the floor's form factor, less the
    // patch's own shadow straight below it. uv1 by hand: the patch gets the
    // texels.
    const float rho = 0.6f, e0 = 3.0f, a = 50.0f, s = 0.1f, h = 1.0f;
    Scene scene;
    Material grey;
    grey.base_color = glm::vec4(rho, rho, rho, 1.0f);
    Material black;
    black.base_color = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    scene.materials = {grey, black};
    Mesh floor = MeshBuilder("floor", 0).quad({-a, 0, a}, {a, 0, a}, {a, 0, -a}, {-a, 0, -a}).build();
    floor.uv1 = {{0.92f, 0.92f}, {0.98f, 0.92f}, {0.92f, 0.98f}, {0.98f, 0.98f}};
    Mesh patch = MeshBuilder("patch", 1).quad({-s, h, -s}, {s, h, -s}, {s, h, s}, {-s, h, s}).build();   // faces down
    patch.uv1 = {{0.05f, 0.05f}, {0.85f, 0.05f}, {0.05f, 0.85f}, {0.85f, 0.85f}};
    scene.meshes = {floor, patch};
    Light sun;
    sun.type = LightType::Directional;
    sun.direction = {0.0f, -1.0f, 0.0f};
    sun.intensity = e0;
    scene.lights = {sun};
    const ReferenceResult r = trace_reference(scene, reference_options(32, 256, 1));

    // Form factor from a point to a parallel rectangle centred below it, half sides x, y at distance h.
    auto form_factor = [](double x, double y, double d) {
        const double A = x / d, B = y / d;
        return 2.0 / M_PI * (A / std::sqrt(1 + A * A) * std::atan(B / std::sqrt(1 + A * A)) +
                             B / std::sqrt(1 + B * B) * std::atan(A / std::sqrt(1 + B * B)));
    };
    const double expected = rho * e0 / M_PI * (form_factor(a, a, h) - form_factor(s, s, h));
    double sum = 0.0, se2 = 0.0, n = 0.0;
    for (const ReferenceTexel& t : reference_texels(scene, 32)) {
        if (t.mesh != 1 || !r.valid[std::size_t(t.y) * 32 + t.x]) continue;
        const float* p = r.lightmap.at(t.x, t.y);
        sum += luminance(p);
        se2 += double(p[3]) * p[3];
        n += 1.0;
    }
    REQUIRE(n > 100);
    const double mean = sum / n, se = std::sqrt(se2) / n;
    std::cout << "sunlit floor seen from above: expected " << expected << ", reference " << mean << " +- " << se << "\n";
    // Off-centre texels see the shadow a little off-axis: 1 % for that.
    CHECK(std::abs(mean - expected) < 4.0 * se + 0.01 * expected);
}

namespace {

// Lambert's polygon formula: the form factor from a point with unit normal n
// to a polygon (vertices in order), i.e. its irradiance / pi per unit radiance.
double polygon_form_factor(glm::dvec3 p, glm::dvec3 n, const std::vector<glm::dvec3>& polygon) {
    double sum = 0.0;
    for (std::size_t i = 0; i < polygon.size(); ++i) {
        const glm::dvec3 a = glm::normalize(polygon[i] - p), b = glm::normalize(polygon[(i + 1) % polygon.size()] - p);
        const double angle = std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0));
        sum += angle * glm::dot(n, glm::normalize(glm::cross(a, b)));
    }
    return std::abs(sum) / (2.0 * M_PI);
}

// A black floor under an emissive square of half side s at height h, facing
// down (or up, away from the floor): only emission seen directly reaches the floor.
Scene emitter_over_floor(float s, float h, bool facing_floor) {
    Scene scene;
    Material black;
    black.base_color = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    Material lamp = black;
    lamp.emissive = glm::vec3(1.0f, 0.5f, 0.25f);
    scene.materials = {black, lamp};
    const float a = 0.3f;
    Mesh floor = MeshBuilder("floor", 0).quad({-a, 0, a}, {a, 0, a}, {a, 0, -a}, {-a, 0, -a}).build();
    floor.uv1 = {{0.05f, 0.05f}, {0.75f, 0.05f}, {0.05f, 0.75f}, {0.75f, 0.75f}};
    MeshBuilder patch("lamp", 1);
    if (facing_floor) patch.quad({-s, h, -s}, {s, h, -s}, {s, h, s}, {-s, h, s});
    else patch.quad({-s, h, s}, {s, h, s}, {s, h, -s}, {-s, h, -s});
    Mesh lamp_mesh = patch.build();
    lamp_mesh.uv1 = {{0.8f, 0.8f}, {0.95f, 0.8f}, {0.8f, 0.95f}, {0.95f, 0.95f}};
    scene.meshes = {floor, lamp_mesh};
    return scene;
}

struct FloorComparison {
    double mean_expected = 0.0, mean = 0.0, se_of_mean = 0.0, within3 = 0.0, mean_rel_se = 0.0;
    std::size_t texels = 0;
};

// The floor's reference luminance against Lambert's formula, texel by texel.
FloorComparison compare_floor(const Scene& scene, const ReferenceResult& r, float s, float h) {
    const double le = 0.2126 * 1.0 + 0.7152 * 0.5 + 0.0722 * 0.25;
    const std::vector<glm::dvec3> square = {{-s, h, -s}, {s, h, -s}, {s, h, s}, {-s, h, s}};
    FloorComparison c;
    double se2 = 0.0;
    for (const ReferenceTexel& t : reference_texels(scene, r.lightmap.width)) {
        if (t.mesh != 0 || !r.valid[std::size_t(t.y) * r.lightmap.width + t.x]) continue;
        const float* p = r.lightmap.at(t.x, t.y);
        const double expected = le * polygon_form_factor(glm::dvec3(t.position), {0, 1, 0}, square);
        c.mean_expected += expected;
        c.mean += luminance(p);
        se2 += double(p[3]) * p[3];
        c.within3 += std::abs(luminance(p) - expected) <= 3.0 * p[3];
        c.mean_rel_se += p[3] / expected;
        ++c.texels;
    }
    const double n = double(std::max<std::size_t>(c.texels, 1));
    c.mean_expected /= n;
    c.mean /= n;
    c.se_of_mean = std::sqrt(se2) / n;
    c.within3 /= n;
    c.mean_rel_se /= n;
    return c;
}

}  // namespace

TEST_CASE("reference: emissive square over a floor matches Lambert's formula (next-event estimation + MIS)",
          "[reference-gt]") {
    const int spp = 64;
    for (const auto& [s, h] : {std::pair{0.05f, 1.0f}, std::pair{2.0f, 0.5f}}) {
        const Scene scene = emitter_over_floor(s, h, true);
        const ReferenceResult r = trace_reference(scene, reference_options(32, spp, 1));
        const FloorComparison c = compare_floor(scene, r, s, h);
        // Cosine sampling alone finds the square with probability F (its form
        // factor), so its relative SE per texel would be sqrt((1 - F) / (F spp)).
        const double f = c.mean_expected / (0.2126 + 0.7152 * 0.5 + 0.0722 * 0.25);
        const double cosine_only_rel_se = std::sqrt((1.0 - f) / (f * spp));
        std::cout << "emissive square, half side " << s << " at " << h << " m: form factor " << f << ", expected "
                  << c.mean_expected << ", reference " << c.mean << " +- " << c.se_of_mean << " over " << c.texels
                  << " texels, " << c.within3 * 100 << " % within 3 SE; mean relative SE " << c.mean_rel_se
                  << " (cosine sampling alone: " << cosine_only_rel_se << ")\n";
        REQUIRE(c.texels > 300);
        CHECK(r.stats.emissive_triangles == 2);
        CHECK(std::abs(c.mean - c.mean_expected) < 4.0 * c.se_of_mean + 1e-3 * c.mean_expected);
        CHECK(c.within3 > 0.95);
        if (s < 0.1f) CHECK(c.mean_rel_se < 0.1 * cosine_only_rel_se);   // small: NEE carries it
        else CHECK(c.mean_rel_se < 1.5 * cosine_only_rel_se);            // large: MIS costs little (measured 1.39x)
    }
    // A single-sided emitter facing away lights nothing.
    const Scene away = emitter_over_floor(0.05f, 1.0f, false);
    const ReferenceResult dark = trace_reference(away, reference_options(32, 16, 1));
    CHECK(compare_floor(away, dark, 0.05f, 1.0f).mean == 0.0);
}

TEST_CASE("reference: adaptive sampling reaches the target relative SE, deterministic for a seed", "[reference-gt]") {
    const Scene scene = atlased(load_scene("builtin:cornell"), 32);
    ReferenceOptions o = reference_options(32, 16);
    o.target_rel_se = 0.05;
    o.max_spp = 2048;
    const ReferenceResult r = trace_reference(scene, o);
    const ReferenceStats& s = r.stats;
    std::cout << "cornell 32^2, 16 spp min, target 0.05, cap 2048: spp " << s.spp_min << " / " << s.spp_mean << " / "
              << s.spp_max << ", mean relative SE " << s.mean_relative_std_error << ", rms SE / mean "
              << s.rms_std_error_over_mean << ", " << s.seconds << " s\n";
    CHECK(s.spp_min >= 16);
    CHECK(s.spp_max <= 2048);
    CHECK(s.spp_mean > 32);
    // Texels stop at the target (relative to max(Y, floor)) unless they hit
    // the cap first: dark texels lit by rare paths (measured: 21 of 466).
    const double floor = 0.01 * s.mean_luminance;
    std::size_t missed = 0;
    for (std::size_t i = 0; i < r.valid.size(); ++i) {
        if (!r.valid[i]) continue;
        const float* p = &r.lightmap.rgba[4 * i];
        missed += p[3] > 0.05 * std::max(luminance(p), floor) * 1.05;
    }
    std::cout << "  " << missed << " of " << s.valid_texels << " texels above the target\n";
    CHECK(missed <= s.valid_texels / 10);
    // The stats count the same texels (without the 5 % slack; the image's SE
    // is a float, so a texel right at the target may tip either way) and
    // their share of the mean relative SE.
    std::size_t above = 0;
    double rel = 0.0, rel_above = 0.0;
    for (std::size_t i = 0; i < r.valid.size(); ++i) {
        if (!r.valid[i]) continue;
        const float* p = &r.lightmap.rgba[4 * i];
        const double q = p[3] / std::max(luminance(p), floor);
        rel += q;
        if (q > 0.05) {
            ++above;
            rel_above += q;
        }
    }
    std::cout << "  stats: " << s.texels_above_target << " above the target, " << s.above_target_share
              << " of the mean relative SE\n";
    CHECK(s.texels_above_target >= missed);
    CHECK(std::abs(double(s.texels_above_target) - double(above)) <= 2.0);
    CHECK(s.above_target_share == Approx(rel_above / rel).margin(0.01));
    CHECK(s.mean_relative_std_error < 0.055);

    ReferenceOptions one_thread = o;
    one_thread.threads = 1;
    CHECK(trace_reference(scene, one_thread).lightmap.rgba == r.lightmap.rgba);
}

TEST_CASE("reference: surface classes (up, down, vertical; interior, exterior; enclosed)", "[reference-gt]") {
    Scene scene;
    Material grey;
    grey.base_color = glm::vec4(0.5f);
    scene.materials = {grey};
    Mesh box = MeshBuilder("room", 0).box({-1, 0, -1}, {1, 2, 1}, 0.0f, true).build();
    for (std::size_t t = 0; t + 2 < box.indices.size(); t += 3) std::swap(box.indices[t + 1], box.indices[t + 2]);
    for (glm::vec3& n : box.normals) n = -n;   // seen from inside: closed, so interior
    scene.meshes.push_back(box);
    scene.meshes.push_back(MeshBuilder("plane", 0).quad({4, -3, 6}, {8, -3, 6}, {8, -3, 2}, {4, -3, 2}).build());
    // A cushion modelled inside out, thinner than a voxel of the default grid
    // (9 / 126 here): its faces look into it, and its texels are enclosed.
    Mesh cushion = MeshBuilder("cushion", 0).box({-0.5f, 1.0f, -0.5f}, {0.5f, 1.03f, 0.5f}, 0.0f, true).build();
    for (std::size_t t = 0; t + 2 < cushion.indices.size(); t += 3) std::swap(cushion.indices[t + 1], cushion.indices[t + 2]);
    for (glm::vec3& n : cushion.normals) n = -n;
    scene.meshes.push_back(cushion);
    scene = atlased(scene, 64);
    const std::vector<std::uint8_t> classes = reference_surface_classes(scene, 64);
    std::size_t wrong = 0, counted = 0, cushion_texels = 0;
    for (const ReferenceTexel& t : reference_texels(scene, 64)) {
        const std::uint8_t c = classes[std::size_t(t.y) * 64 + t.x];
        std::uint8_t expected = 0;
        if (t.mesh == 1) expected = kSurfaceUp | kSurfaceExterior | kSurfaceNotEnclosed;
        else if (t.mesh == 2 && std::abs(t.normal.y) > 0.9f) {
            expected = (t.normal.y > 0 ? kSurfaceUp : kSurfaceDown) | kSurfaceInterior | kSurfaceEnclosed;
            ++cushion_texels;
        } else if (t.mesh == 2) continue;   // its rim, 3 cm high
        else if (t.position.y < 1e-3f) expected = kSurfaceUp | kSurfaceInterior;
        else if (t.position.y > 2.0f - 1e-3f) expected = kSurfaceDown | kSurfaceInterior;
        else if (std::abs(t.normal.y) < 0.5f) expected = kSurfaceVertical | kSurfaceInterior;
        else continue;   // an edge texel of a wall with a floor or ceiling normal
        // The room's texels are not enclosed, but for those within a voxel or
        // two of a second wall (its edges), which may go either way.
        if (t.mesh == 0) {
            std::array<float, 6> to_plane{1.0f - t.position.x, 1.0f + t.position.x, 1.0f - t.position.z,
                                          1.0f + t.position.z, t.position.y, 2.0f - t.position.y};
            std::sort(to_plane.begin(), to_plane.end());   // [0]: its own wall
            if (to_plane[1] < 0.15f) continue;
            expected |= kSurfaceNotEnclosed;
        }
        wrong += c != expected;
        ++counted;
    }
    std::cout << "surface classes: " << wrong << " of " << counted << " texels not as expected (" << cushion_texels
              << " on the inside-out cushion)\n";
    CHECK(counted > 1000);
    CHECK(cushion_texels > 20);
    CHECK(wrong == 0);
    CHECK(class_map_has_enclosure(classes));
    CHECK_FALSE(class_map_has_enclosure(std::vector<std::uint8_t>{0, kSurfaceUp | kSurfaceInterior}));
    // Classes exactly on the surface texels.
    std::size_t classified = 0;
    for (std::uint8_t c : classes) classified += c != 0;
    CHECK(classified == reference_texels(scene, 64).size());
}

TEST_CASE("reference: noise falls as 1/sqrt(spp); same seed, same result", "[reference-gt]") {
    const Scene scene = atlased(load_scene("builtin:cornell"), 32);
    const ReferenceResult a = trace_reference(scene, reference_options(32, 16));
    const ReferenceResult b = trace_reference(scene, reference_options(32, 64));
    const double ratio = a.stats.mean_std_error / b.stats.mean_std_error;
    const double ratio_rel = a.stats.mean_relative_std_error / b.stats.mean_relative_std_error;
    std::cout << "cornell 32^2: mean SE at 16 spp " << a.stats.mean_std_error << ", at 64 spp " << b.stats.mean_std_error
              << " (ratio " << ratio << ", relative SE " << a.stats.mean_relative_std_error << " -> "
              << b.stats.mean_relative_std_error << ", ratio " << ratio_rel << "; 1/sqrt(spp) predicts 2); "
              << a.stats.seconds << " s and " << b.stats.seconds << " s\n";
    CHECK(ratio > 1.6);
    CHECK(ratio < 2.5);
    CHECK(ratio_rel > 1.6);
    CHECK(ratio_rel < 2.5);
    CHECK(a.stats.non_finite_samples == 0);

    ReferenceOptions one_thread = reference_options(32, 16);
    one_thread.threads = 1;
    const ReferenceResult again = trace_reference(scene, one_thread);
    CHECK(again.lightmap.rgba == a.lightmap.rgba);   // independent of the thread count
    ReferenceOptions other_seed = reference_options(32, 16);
    other_seed.seed = 8;
    CHECK(trace_reference(scene, other_seed).lightmap.rgba != a.lightmap.rgba);
}

TEST_CASE("reference: Cornell colour bleeding, texels match the TSG, agreement with the VCT bake", "[reference-gt]") {
    const int size = 64;
    const Scene scene = atlased(load_scene("builtin:cornell"), size);
    const ReferenceResult full = trace_reference(scene, reference_options(size, 64));
    const ReferenceResult one = trace_reference(scene, reference_options(size, 64, 1));
    std::cout << "cornell 64^2 reference: " << full.stats.valid_texels << " valid (" << full.stats.buried_texels
              << " buried), 64 spp, " << full.stats.seconds << " s, mean relative SE "
              << full.stats.mean_relative_std_error << "; 1 bounce " << one.stats.seconds << " s, mean relative SE "
              << one.stats.mean_relative_std_error << "\n";
    CHECK(full.stats.non_finite_samples == 0);

    // The red wall reflects red onto the floor next to it.
    const glm::dvec3 near_red = mean_where(scene, full, [](glm::vec3 p) { return p.y < 0.01f && p.x < -0.75f && p.z > 0.2f; });
    const glm::dvec3 near_green = mean_where(scene, full, [](glm::vec3 p) { return p.y < 0.01f && p.x > 0.75f && p.z > 0.2f; });
    const double red_ratio = near_red.r / near_red.g, green_ratio = near_green.r / near_green.g;
    std::cout << "reference floor near red wall r/g " << red_ratio << ", near green wall r/g " << green_ratio << "\n";
    CHECK(red_ratio > 1.2 * green_ratio);
    // More bounces only add light.
    const glm::dvec3 all_full = mean_where(scene, full, [](glm::vec3) { return true; });
    const glm::dvec3 all_one = mean_where(scene, one, [](glm::vec3) { return true; });
    CHECK(all_full.g > all_one.g);

    // The VCT bake of the same atlas (bake_scene atlases it the same way).
    BakeOptions o;
    o.lightmap = size;
    o.voxels = 64;
    o.camera_position = glm::vec3(0.0f, 1.0f, 3.9f);
    auto vct1 = test::bake_scene(load_scene("builtin:cornell"), o);
    o.bounces = 3;
    auto vct3 = test::bake_scene(load_scene("builtin:cornell"), o);
    REQUIRE(vct1->scene.meshes.size() == scene.meshes.size());
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) REQUIRE(vct1->scene.meshes[m].uv1 == scene.meshes[m].uv1);

    // Which texels have a surface: the CPU copy of the TSG against the TSG.
    std::size_t gpu_valid = 0, both = 0;
    std::vector<std::uint8_t> surface(std::size_t(size) * size, 0);
    for (const ReferenceTexel& t : reference_texels(scene, size)) surface[std::size_t(t.y) * size + t.x] = 1;
    for (std::size_t i = 0; i < surface.size(); ++i) {
        const bool gpu = vct1->positions.rgba[4 * i + 3] > 0.0f;
        gpu_valid += gpu;
        both += gpu && surface[i];
    }
    std::cout << "surface texels: TSG " << gpu_valid << ", reference " << full.stats.surface_texels << ", both " << both << "\n";
    CHECK(both >= 0.98 * gpu_valid);
    CHECK(both >= 0.98 * full.stats.surface_texels);

    const LightmapError e1 = lightmap_error(vct1->lightmap, one.lightmap, one.valid);
    const LightmapError e3 = lightmap_error(vct3->lightmap, full.lightmap, full.valid);
    const LightmapError e1_full = lightmap_error(vct1->lightmap, full.lightmap, full.valid);
    for (auto [name, e] : {std::pair{"VCT 1 bounce vs reference 1 bounce", e1}, std::pair{"VCT 3 bounces vs reference", e3},
                           std::pair{"VCT 1 bounce vs reference", e1_full}})
        std::cout << name << ": " << e.compared << " texels, RMSE " << e.rmse << " (relative " << e.relative_rmse
                  << "), mean relative error " << e.mean_relative << ", max " << e.max_abs << ", bias " << e.bias
                  << ", mean reference " << e.mean_reference << ", mean VCT " << e.mean_test << "\n";
    // Where they differ: per surface, 1 bounce each.
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        glm::dvec3 ref(0.0), vct(0.0);
        std::size_t count = 0;
        for (const ReferenceTexel& t : reference_texels(scene, size)) {
            if (t.mesh != int(m) || !one.valid[std::size_t(t.y) * size + t.x]) continue;
            ref += glm::dvec3(glm::make_vec3(one.lightmap.at(t.x, t.y)));
            vct += glm::dvec3(glm::make_vec3(vct1->lightmap.at(t.x, t.y)));
            ++count;
        }
        if (!count) continue;
        ref /= double(count);
        vct /= double(count);
        std::cout << "  " << scene.meshes[m].name << ": reference " << ref.r << " " << ref.g << " " << ref.b << ", VCT "
                  << vct.r << " " << vct.g << " " << vct.b << "\n";
    }
    CHECK(e1.non_finite == 0);
    CHECK(e1.compared == one.stats.valid_texels);
    // Loose bounds, a little above what was measured here (1 bounce: relative
    // RMSE 0.97, mean relative error 1.0, bias -21 %; 3 bounces against the
    // full reference: relative RMSE 0.79): the cone tracer lights the floor
    // with its own voxels and loses most of the light reaching the ceiling
    // (docs/reference.md). A lightmap from another scene or layout, or in
    // other units, fails these.
    CHECK(e1.relative_rmse < 1.2);
    CHECK(e1.mean_relative < 1.2);
    CHECK(std::abs(e1.bias) < 0.35 * e1.mean_reference);
    CHECK(e3.relative_rmse < 1.0);
}

TEST_CASE("reference: degenerate input gives finite output", "[reference-gt]") {
    Scene scene;
    Material white;
    white.base_color = glm::vec4(0.8f);
    Material lamp;
    lamp.emissive = glm::vec3(2.0f);
    scene.materials = {white, lamp};
    // A floor with uv1 by hand, plus three bad triangles: zero world area (collinear),
    // zero uv1 area (a texel-less chart), and normals that cancel.
    Mesh floor = MeshBuilder("floor", 0).quad({-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, {-1, 0, -1}).build();
    floor.uv1 = {{0.1f, 0.1f}, {0.5f, 0.1f}, {0.1f, 0.5f}, {0.5f, 0.5f}};
    auto add_triangle = [&](glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec2 ua, glm::vec2 ub, glm::vec2 uc, glm::vec3 na,
                            glm::vec3 nb, glm::vec3 nc) {
        const auto base = static_cast<std::uint32_t>(floor.positions.size());
        floor.positions.insert(floor.positions.end(), {a, b, c});
        floor.normals.insert(floor.normals.end(), {na, nb, nc});
        floor.uv0.insert(floor.uv0.end(), {ua, ub, uc});
        floor.uv1.insert(floor.uv1.end(), {ua, ub, uc});
        floor.indices.insert(floor.indices.end(), {base, base + 1, base + 2});
    };
    const glm::vec3 up(0, 1, 0);
    add_triangle({0, 0.5f, 0}, {0.5f, 0.5f, 0}, {1, 0.5f, 0}, {0.6f, 0.6f}, {0.7f, 0.6f}, {0.6f, 0.7f}, up, up, up);
    add_triangle({0, 0.3f, 0}, {0.2f, 0.3f, 0}, {0, 0.3f, 0.2f}, {0.8f, 0.8f}, {0.8f, 0.8f}, {0.8f, 0.8f}, up, up, up);
    add_triangle({0, 0.2f, 0}, {0.2f, 0.2f, 0}, {0, 0.2f, 0.2f}, {0.6f, 0.8f}, {0.7f, 0.8f}, {0.6f, 0.9f}, up, -up, glm::vec3(0));
    scene.meshes.push_back(floor);
    Mesh panel = MeshBuilder("lamp", 1).quad({-0.3f, 1, -0.3f}, {0.3f, 1, -0.3f}, {0.3f, 1, 0.3f}, {-0.3f, 1, 0.3f}).build();
    panel.uv1 = {{0.6f, 0.1f}, {0.9f, 0.1f}, {0.6f, 0.4f}, {0.9f, 0.4f}};
    scene.meshes.push_back(panel);
    Light sun;
    sun.type = LightType::Directional;
    sun.direction = glm::normalize(glm::vec3(0.3f, -1.0f, 0.2f));
    sun.intensity = 3.0f;
    scene.lights = {sun};

    const ReferenceResult r = trace_reference(scene, reference_options(32, 8));
    std::size_t bad = test::non_finite_values(r.lightmap);
    std::cout << "degenerate by hand: " << r.stats.valid_texels << " valid texels, " << bad << " non-finite values\n";
    CHECK(bad == 0);
    CHECK(r.stats.non_finite_samples == 0);
    CHECK(r.stats.valid_texels > 50);
    // The floor sees the lamp and the sunlit... nothing: the panel's light.
    CHECK(mean_where(scene, r, [](glm::vec3 p) { return p.y == 0.0f; }).g > 0.0);

    // The same scene through the atlas generator (it gives degenerate
    // triangles charts of their own), and with a light inside nothing at all.
    Scene a = scene;
    for (Mesh& m : a.meshes) m.uv1.clear();
    a = atlased(a, 32);
    Light point;
    point.position = {0, 0.5f, 0};
    point.intensity = 1e9f;
    point.range = 0.5f;
    a.lights.push_back(point);
    const ReferenceResult ra = trace_reference(a, reference_options(32, 8));
    bad = test::non_finite_values(ra.lightmap);
    std::cout << "degenerate atlased: " << ra.stats.valid_texels << " valid texels, " << bad << " non-finite values\n";
    CHECK(bad == 0);
    CHECK(ra.stats.valid_texels > 50);

    // Clear errors for bad input.
    Scene no_uv = scene;
    no_uv.meshes[0].uv1.clear();
    CHECK_THROWS_WITH(trace_reference(no_uv, reference_options(32, 8)), Catch::Contains("no lightmap uv1"));
    CHECK_THROWS_WITH(trace_reference(scene, reference_options(32, 0)), Catch::Contains("spp must be at least 1"));
    CHECK_THROWS_WITH(trace_reference(scene, reference_options(32, 4, 0)), Catch::Contains("max bounces"));
}

TEST_CASE("lightmap_error: exact numbers on hand-made images", "[reference-gt]") {
    // Grey values, so the luminance is the value (the weights sum to 1).
    auto image = [](std::vector<float> grey) {
        FloatImage img;
        img.width = 2;
        img.height = 2;
        for (float g : grey) img.rgba.insert(img.rgba.end(), {g, g, g, 0.0f});
        return img;
    };
    const FloatImage ref = image({1.0f, 2.0f, 0.0f, 4.0f});
    const FloatImage vct = image({1.5f, 1.0f, 0.001f, 100.0f});
    const std::vector<std::uint8_t> mask = {1, 1, 1, 0};
    const LightmapError e = lightmap_error(vct, ref, mask);
    CHECK(e.compared == 3);
    CHECK(e.non_finite == 0);
    CHECK(e.mean_reference == Approx(1.0));
    CHECK(e.floor == Approx(0.01));
    CHECK(e.rmse == Approx(std::sqrt((0.25 + 1.0 + 1e-6) / 3.0)).epsilon(1e-5));
    // |d| / max(ref, 0.01): 0.5 / 1, 1 / 2, 0.001 / 0.01.
    CHECK(e.mean_relative == Approx((0.5 + 0.5 + 0.1) / 3.0).epsilon(1e-4));
    CHECK(e.max_abs == Approx(1.0));
    CHECK(e.bias == Approx((0.5 - 1.0 + 0.001) / 3.0).epsilon(1e-4));
    CHECK(e.relative_rmse == Approx(e.rmse));

    // Identical images: zero error; a NaN is skipped and counted.
    const LightmapError same = lightmap_error(ref, ref, {1, 1, 1, 1});
    CHECK(same.rmse == 0.0);
    CHECK(same.mean_relative == 0.0);
    FloatImage with_nan = vct;
    with_nan.rgba[0] = std::nanf("");
    const LightmapError n = lightmap_error(with_nan, ref, mask);
    CHECK(n.non_finite == 1);
    CHECK(n.compared == 2);

    // The error map: d = (vct - ref) / max(ref, floor) as R (too bright) and
    // B (too dark); nothing outside the mask, no G or A.
    const FloatImage map = lightmap_error_map(vct, ref, mask, e.floor);
    REQUIRE(map.rgba.size() == ref.rgba.size());
    CHECK(map.rgba[0] == Approx(0.5f));     // 1.5 against 1
    CHECK(map.rgba[2] == 0.0f);
    CHECK(map.rgba[4] == 0.0f);             // 1 against 2: -0.5
    CHECK(map.rgba[6] == Approx(0.5f));
    CHECK(map.rgba[8] == Approx(0.1f).epsilon(1e-3));   // 0.001 against the floor 0.01
    for (int k = 0; k < 4; ++k) CHECK(map.rgba[12 + k] == 0.0f);   // masked out
    for (int t = 0; t < 4; ++t) CHECK(map.rgba[4 * t + 1] + map.rgba[4 * t + 3] == 0.0f);
    CHECK_THROWS_AS(lightmap_error_map(vct, ref, {1, 1}, e.floor), std::invalid_argument);

    // The mask a reference EXR carries in A.
    FloatImage r2 = ref;
    r2.rgba[3] = -1.0f;
    CHECK(reference_mask(r2) == std::vector<std::uint8_t>{0, 1, 1, 1});

    // The reference's noise taken out: SE in A (negative = 0), per texel
    // 0.3, 0.4, 0.5 on the mask: mean SE^2 = (0.09 + 0.16 + 0.25) / 3.
    FloatImage noisy = ref;
    noisy.rgba[3] = 0.3f;
    noisy.rgba[7] = 0.4f;
    noisy.rgba[11] = 0.5f;
    const LightmapError nc = lightmap_error(vct, noisy, mask);
    CHECK(nc.reference_noise_rms == Approx(std::sqrt(0.5 / 3.0)).epsilon(1e-6));
    CHECK(nc.rmse_noise_corrected == Approx(std::sqrt((0.25 + 1.0 + 1e-6 - 0.5) / 3.0)).epsilon(1e-5));
    CHECK(nc.relative_rmse_noise_corrected == Approx(nc.rmse_noise_corrected));   // mean reference 1
    CHECK(nc.mean_ratio == Approx((1.5 + 1.0 + 0.001) / 3.0).epsilon(1e-6));
    // More noise than error: 0, not an imaginary number.
    FloatImage very_noisy = noisy;
    very_noisy.rgba[3] = very_noisy.rgba[7] = very_noisy.rgba[11] = 2.0f;
    CHECK(lightmap_error(vct, very_noisy, mask).rmse_noise_corrected == 0.0);
    CHECK(e.rmse_noise_corrected == Approx(e.rmse));   // A = 0: nothing to take out
    CHECK(e.mean_ratio == Approx(e.mean_test / e.mean_reference));

    // Per class: texel 0 up + exterior, 1 down + interior, 2 vertical + interior, 3 (masked out) up.
    const std::vector<std::uint8_t> classes = {kSurfaceUp | kSurfaceExterior, kSurfaceDown | kSurfaceInterior,
                                               kSurfaceVertical | kSurfaceInterior, kSurfaceUp};
    const std::vector<ClassError> by_class = lightmap_error_by_class(vct, ref, mask, classes);
    REQUIRE(by_class.size() == kSurfaceClasses.size());
    auto find = [&](const char* name) {
        for (const ClassError& c : by_class)
            if (std::string(c.name) == name) return c.error;
        FAIL(name);
        return LightmapError{};
    };
    CHECK(find("up").compared == 1);
    CHECK(find("up").rmse == Approx(0.5));
    CHECK(find("up").mean_ratio == Approx(1.5));
    CHECK(find("down").rmse == Approx(1.0));
    CHECK(find("vertical").compared == 1);
    CHECK(find("vertical").mean_relative == Approx(0.1).epsilon(1e-4));   // the whole mask's floor 0.01
    CHECK(find("interior").compared == 2);
    CHECK(find("interior").rmse == Approx(std::sqrt((1.0 + 1e-6) / 2.0)).epsilon(1e-5));
    CHECK(find("interior").floor == Approx(0.01));
    CHECK(find("exterior").compared == 1);
    CHECK_THROWS_WITH(lightmap_error_by_class(vct, ref, mask, {1, 2}), Catch::Contains("class map has 2 entries"));

    FloatImage small = ref;
    small.width = 1;
    CHECK_THROWS_WITH(lightmap_error(small, ref, mask), Catch::Contains("sizes differ"));
    CHECK_THROWS_WITH(lightmap_error(vct, ref, {1, 1}), Catch::Contains("mask has 2 entries for 4 texels"));
}

TEST_CASE("inside test: points within closed geometry, and benchmark views never start there", "[reference-gt]") {
    Scene scene;
    Material m;
    scene.materials = {m};
    scene.meshes.push_back(MeshBuilder("block", 0).box({0, 0, 0}, {1, 1, 1}, 0.0f, true).build());
    scene.meshes.push_back(test::inward_box("room", {-3, -1, -3}, {3, 3, 3}, 0));
    const InsideTest solid(scene);
    CHECK(solid.inside({0.5f, 0.5f, 0.5f}));     // in the block
    CHECK_FALSE(solid.inside({2.0f, 0.5f, 0.5f}));   // in the room, beside it

    // builtin:cornell's second view used to stand inside the tall block, then
    // just behind its face, which filled the frame: an eye must be out of
    // every solid and look into the room, not into a solid a step ahead.
    const Scene cornell = load_scene("builtin:cornell");
    const InsideTest cornell_solid(cornell);
    for (const ExperimentView& v : experiment_views(cornell, cornell.cameras.at(0), 6, 16.0f / 9.0f)) {
        INFO(v.name);
        CHECK_FALSE(cornell_solid.inside(v.pose.position));
        CHECK_FALSE(cornell_solid.inside(v.pose.position + 0.1f * v.pose.forward()));
    }
}
