// Texture-space voxel cone tracing on hard cases. Each test prints what it
// measures; thresholds come from physics (energy bounds, zero light where none
// can arrive), with the slack the voxel approximation needs stated inline.
#include "engine/camera.h"
#include "engine/direct_renderer.h"
#include "engine/mesh_builder.h"
#include "engine/atlas.h"
#include "engine/scene_loader.h"
#include "gi/lightmap_error.h"
#include "gi/reference_tracer.h"
#include "gi/gi_sources.h"
#include "tests/gi_fixture.h"
#include "tests/image_compare.h"

#include <catch2/catch.hpp>

#include <cstring>
#include <iostream>

using namespace lc;

namespace {

Material grey(float albedo) {
    Material m;
    m.base_color = glm::vec4(glm::vec3(albedo), 1.0f);
    return m;
}

Light point_light(glm::vec3 p, float intensity) {
    Light l;
    l.type = LightType::Point;
    l.position = p;
    l.intensity = intensity;
    return l;
}

BakeOptions small_bake(int lightmap = 128, int voxels = 64) {
    return test::bake_options(lightmap, voxels, glm::vec3(0.0f, 1.0f, 3.9f));
}

Scene scaled(Scene s, float k) {
    for (Mesh& m : s.meshes)
        for (glm::vec3& p : m.positions) p *= k;
    for (Light& l : s.lights) {
        l.position *= k;
        l.intensity *= k * k;   // same illuminance at the scaled distances
    }
    for (Camera& c : s.cameras) { c.position *= k; c.znear *= k; c.zfar *= k; }
    return s;
}

// A closed 2 x 2 x 2 room of one albedo lit by a point light inside.
Scene closed_white_box(float albedo) {
    Scene scene;
    scene.materials = {grey(albedo)};
    scene.meshes.push_back(test::inward_box("room", {-1, 0, -1}, {1, 2, 1}, 0));
    scene.lights = {point_light({0.2f, 1.1f, -0.1f}, 2.0f)};
    return scene;
}

}  // namespace

TEST_CASE("Cornell box: colour bleeding, indirect ceiling, lightmap agrees with screen-vct", "[gi]") {
    auto b = test::bake_scene(load_scene("builtin:cornell"), small_bake(256, 64));
    CHECK(b->stats.nan_texels == 0);
    CHECK(b->stats.valid_texels > 10000);

    // Lightmap RGB on the floor next to each wall: the red wall reflects red.
    const glm::dvec3 near_red = test::mean_irradiance(*b, [](glm::vec3 p) { return p.y < 0.01f && p.x < -0.75f && p.z > 0.2f; });
    const glm::dvec3 near_green = test::mean_irradiance(*b, [](glm::vec3 p) { return p.y < 0.01f && p.x > 0.75f && p.z > 0.2f; });
    const double red_ratio = near_red.r / near_red.g, green_ratio = near_green.r / near_green.g;
    std::cout << "floor near red wall r/g " << red_ratio << ", near green wall r/g " << green_ratio << "\n";
    CHECK(red_ratio > 1.2 * green_ratio);

    // The spot light cannot reach the ceiling: all its light there is indirect.
    const glm::dvec3 ceiling = test::mean_irradiance(*b, [](glm::vec3 p) { return p.y > 1.99f && std::abs(p.x) > 0.4f; });
    std::cout << "ceiling indirect irradiance/pi " << ceiling.g << "\n";
    CHECK(ceiling.g > 1e-3);

    // The same cones per pixel: the view-dependent reference.
    const Camera camera = choose_camera(b->scene, {});
    DirectRenderer renderer(*b->gpu, {512});
    renderer.set_output(RenderOutput::Indirect);
    LightmapGi lightmap(b->baker->lightmap());
    ScreenVctGi screen(b->baker->grid(), b->baker->radiance(), b->baker->cones(), b->baker->area_lights());
    const int w = 128, h = 96;
    renderer.set_gi(&lightmap);
    const FloatImage from_lightmap = renderer.render(camera, w, h);
    renderer.set_gi(&screen);
    const FloatImage per_pixel = renderer.render(camera, w, h);
    const double s = test::ssim(test::luminance_of(from_lightmap), test::luminance_of(per_pixel), w, h);
    std::cout << "SSIM(lightmap indirect, screen-vct indirect) = " << s << "\n";
    // The paper reports > 0.93 on its scenes; the two differ only by texel
    // quantization and where the specular cone starts, so expect at least that.
    CHECK(s > 0.93);
}

TEST_CASE("anisotropic mips: each axis texture holds +axis and -axis apart, the gap between them empty", "[gi]") {
    // gi/light_injection.h, AnisoLayout. Cornell's side walls are lit inside
    // only: in the grid's outermost cells a cone travelling outwards meets a
    // wall's lit face first, one travelling inwards its dark outside. So the
    // +x half of the x texture is bright at x = max and the -x half at
    // x = 0, and not the other way round; a swapped or overlapping half, or
    // light in the gap, fails this.
    auto b = test::bake_scene(load_scene("builtin:cornell"), small_bake(64, 32));
    const RadianceVolume v = b->baker->radiance();
    const AnisoLayout& layout = v.layout;
    REQUIRE(layout.half == 16);
    REQUIRE(layout.levels == b->baker->grid().levels() - 1);
    for (int level = 0; level < layout.levels; ++level) {
        const int half = layout.half >> level, gap = layout.gap >> level, width = layout.width() >> level;
        REQUIRE(gap >= 1);
        std::vector<float> texels(static_cast<std::size_t>(width) * half * half * 4);
        glGetTextureImage(v.aniso_pairs[0], level, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(texels.size() * sizeof(float)),
                          texels.data());
        // Luminance summed over one x column of the packed texture.
        auto column = [&](int x) {
            double sum = 0.0;
            for (int z = 0; z < half; ++z)
                for (int y = 0; y < half; ++y) {
                    const float* t = &texels[4 * (static_cast<std::size_t>(x) + width * (y + static_cast<std::size_t>(half) * z))];
                    sum += 0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2];
                }
            return sum;
        };
        for (int x = half; x < half + gap; ++x) CHECK(column(x) == 0.0);
        const int negative = half + gap;
        const double plus_far = column(half - 1), plus_near = column(0);
        const double minus_far = column(negative + half - 1), minus_near = column(negative);
        INFO("level " << level << ": +x at x=0 / max " << plus_near << " / " << plus_far << ", -x " << minus_near << " / "
                      << minus_far);
        CHECK(plus_far > 2.0 * minus_far);
        CHECK(minus_near > 2.0 * plus_near);
    }
}

TEST_CASE("the per-pixel cone tracer's depth pre-pass changes no pixel", "[gi][render]") {
    // Shading only the nearest surface (early depth test after a depth-only
    // pass) must give the picture of plain forward shading, bit for bit but
    // for ties between coplanar surfaces, which builtin:cornell has none of.
    auto b = test::bake_scene(load_scene("builtin:cornell"), small_bake(64, 32));
    const Camera camera = choose_camera(b->scene, {});
    DirectRenderer renderer(*b->gpu, {256});
    ScreenVctGi screen(b->baker->grid(), b->baker->radiance(), b->baker->cones(), b->baker->area_lights());
    renderer.set_gi(&screen);
    CHECK(renderer.uses_depth_prepass());   // Auto: per-pixel cones
    const FloatImage with = renderer.render(camera, 96, 72);
    renderer.set_depth_prepass(DepthPrepass::Off);
    CHECK_FALSE(renderer.uses_depth_prepass());
    const FloatImage without = renderer.render(camera, 96, 72);
    REQUIRE(with.rgba.size() == without.rgba.size());
    double max_diff = 0.0, sum = 0.0;
    for (std::size_t i = 0; i < with.rgba.size(); ++i) {
        max_diff = std::max(max_diff, double(std::abs(with.rgba[i] - without.rgba[i])));
        sum += without.rgba[i];
    }
    std::cout << "depth pre-pass: max |difference| " << max_diff << " (mean value " << sum / with.rgba.size() << ")\n";
    CHECK(sum > 0.0);
    CHECK(max_diff < 1e-5);
    LightmapGi lightmap(b->baker->lightmap());
    renderer.set_gi(&lightmap);
    renderer.set_depth_prepass(DepthPrepass::Auto);
    CHECK_FALSE(renderer.uses_depth_prepass());   // a lightmap fetch is cheaper than a second pass
}

TEST_CASE("closed white box: bounces grow towards the geometric-series limit, never past it", "[gi][bounces]") {
    const float albedo = 0.5f;
    const Scene scene = closed_white_box(albedo);
    std::vector<double> mean;
    for (int bounces = 1; bounces <= 4; ++bounces) {
        BakeOptions o = small_bake(128, 32);
        o.bounces = bounces;
        o.bounce_tail = false;   // the series itself, term by term
        auto b = test::bake_scene(scene, o);
        REQUIRE(b->stats.nan_texels == 0);
        mean.push_back(test::mean_irradiance(*b, [](glm::vec3) { return true; }).g);
        std::cout << "bounces " << bounces << ": mean irradiance/pi " << mean.back() << "\n";
    }
    // In a closed room every reflected photon lands on a wall again, so each
    // bounce adds at most `albedo` times the previous one: L_n <= L_1 / (1 - a).
    const double limit = mean[0] / (1.0 - albedo);
    std::cout << "geometric-series limit " << limit << "\n";
    for (std::size_t i = 1; i < mean.size(); ++i) {
        CHECK(mean[i] > mean[i - 1]);
        CHECK(mean[i] <= limit * 1.001);
    }
    // And the increments shrink geometrically.
    CHECK(mean[3] - mean[2] < mean[2] - mean[1]);
    CHECK(mean[2] - mean[1] < mean[1] - mean[0]);
}

// The geometric tail (gi/bounce.h): 3 traced bounces, the last carrying the
// extrapolated rest of the series, against the series itself summed to 12
// bounces (where its increments are below 0.1 % of the total). In a closed
// room of one albedo the increments shrink by a nearly constant ratio, so the
// extrapolation should land on the limit, not just nearer to it.
TEST_CASE("closed white box: three bounces with the geometric tail reach the many-bounce limit", "[gi][bounces]") {
    const float albedo = 0.5f;
    const Scene scene = closed_white_box(albedo);
    auto mean_of = [&](int bounces, bool tail) {
        BakeOptions o = small_bake(128, 32);
        o.bounces = bounces;
        o.bounce_tail = tail;
        auto b = test::bake_scene(scene, o);
        REQUIRE(b->stats.nan_texels == 0);
        return test::mean_irradiance(*b, [](glm::vec3) { return true; }).g;
    };
    const double first = mean_of(1, false), three = mean_of(3, false), many = mean_of(12, false);
    const double tail = mean_of(3, true);
    std::cout << "bounce tail: 3 bounces " << three << ", 3 with the tail " << tail << ", 12 bounces " << many
              << ", physical limit " << first / (1.0 - albedo) << "\n";
    CHECK(std::abs(tail - many) < 0.02 * many);
    CHECK(std::abs(tail - many) < 0.25 * (many - three));   // most of the missing bounces recovered
    CHECK(tail <= first / (1.0 - albedo) * 1.001);           // never past the closed room's limit
}

TEST_CASE("light leaking through walls 0.5 to 4 voxels thick", "[gi][leak]") {
    const int voxels = 64;
    const glm::vec3 lo(-2, 0, -1), hi(2, 2, 1);
    const float voxel = fit_voxel_grid(Bounds{lo, hi}, voxels).voxel_size();
    for (float thickness_voxels : {0.5f, 1.0f, 2.0f, 4.0f}) {
        const float t = thickness_voxels * voxel;
        Scene scene;
        scene.materials = {grey(0.7f)};
        scene.meshes.push_back(test::inward_box("rooms", lo, hi, 0));
        scene.meshes.push_back(MeshBuilder("wall", 0).box({-t / 2, 0, -1}, {t / 2, 2, 1}, 0.0f, false).build());
        scene.lights = {point_light({-1.0f, 1.0f, 0.0f}, 4.0f)};
        auto b = test::bake_scene(scene, small_bake(128, voxels));
        REQUIRE(b->stats.nan_texels == 0);
        const float edge = t * 0.49f;
        const double lit = test::mean_irradiance(*b, [&](glm::vec3 p) { return p.x < -edge; }).g;
        const double dark = test::mean_irradiance(*b, [&](glm::vec3 p) { return p.x > edge; }).g;
        const double leak = dark / lit;
        std::cout << "wall " << thickness_voxels << " voxels: lit room " << lit << ", dark room " << dark
                  << ", leak ratio " << leak << "\n";
        CHECK(lit > 0.0);
        // No light can reach the dark room: anything there leaked. From two
        // voxels up the wall fills whole voxels on both sides, so allow 2 %.
        if (thickness_voxels >= 2.0f) CHECK(leak < 0.02);
    }
}

TEST_CASE("no NaN or Inf texels on hard cases", "[gi][stability]") {
    const Scene cornell = load_scene("builtin:cornell");
    struct Case {
        const char* name;
        Scene scene;
    };
    std::vector<Case> cases;
    cases.push_back({"scale 1e-3", scaled(cornell, 1e-3f)});
    cases.push_back({"scale 1e4", scaled(cornell, 1e4f)});
    {
        Scene s = cornell;   // a point light inside the tall block
        s.lights = {point_light({-0.4f, 0.6f, -0.3f}, 10.0f)};
        cases.push_back({"light inside geometry", s});
    }
    {
        Scene s = cornell;   // sun skimming the floor
        Light sun;
        sun.type = LightType::Directional;
        sun.direction = glm::normalize(glm::vec3(1.0f, -0.002f, 0.0f));
        sun.intensity = 5.0f;
        s.lights = {sun};
        cases.push_back({"grazing light", s});
    }
    {
        Scene s = cornell;
        for (Material& m : s.materials) { m.base_color = glm::vec4(0, 0, 0, 1); m.emissive = glm::vec3(0); }
        cases.push_back({"zero albedo", s});
    }
    {
        Scene s = cornell;
        s.lights[0].intensity = 1e9f;
        cases.push_back({"very bright light", s});
    }
    for (Case& c : cases) {
        BakeOptions o = small_bake(64, 32);
        o.camera_position = c.scene.cameras[0].position;
        o.bounces = 2;
        auto b = test::bake_scene(c.scene, o);
        const std::size_t bad = test::non_finite_values(b->lightmap);
        double peak = 0.0;
        for (float v : b->lightmap.rgba) peak = std::max(peak, double(v));
        std::cout << c.name << ": " << bad << " non-finite values, peak " << peak << "\n";
        CHECK(b->stats.nan_texels == 0);
        CHECK(bad == 0);
    }
}

TEST_CASE("two bakes give bit-identical lightmaps", "[gi][determinism]") {
    BakeOptions o = small_bake(128, 32);
    o.bounces = 2;
    auto a = test::bake_scene(load_scene("builtin:cornell"), o);
    auto b = test::bake_scene(load_scene("builtin:cornell"), o);
    REQUIRE(a->lightmap.rgba.size() == b->lightmap.rgba.size());
    CHECK(std::memcmp(a->lightmap.rgba.data(), b->lightmap.rgba.data(), a->lightmap.rgba.size() * sizeof(float)) == 0);
}

TEST_CASE("occupancy volume: 1 exactly where a cell of levels 1.. holds a voxel with opacity", "[gi][skip]") {
    auto b = test::bake_scene(load_scene("builtin:cornell"), small_bake(64, 32));
    const Voxelizer& voxels = b->baker->voxelizer();
    const int r = voxels.grid().resolution;
    std::vector<std::uint8_t> albedo(static_cast<std::size_t>(r) * r * r * 4);
    glGetTextureImage(voxels.albedo_opacity(), 0, GL_RGBA, GL_UNSIGNED_BYTE, static_cast<GLsizei>(albedo.size()),
                      albedo.data());
    // The CPU's own pyramid: level 0 = the voxels, each level any of its 8 children.
    std::vector<std::uint8_t> below(albedo.size() / 4);
    for (std::size_t i = 0; i < below.size(); ++i) below[i] = albedo[4 * i + 3] > 0;
    int size = r;
    std::size_t empty = 0, held = 0;
    for (int level = 0; level < voxels.grid().levels() - 1; ++level) {
        const int n = size / 2;
        std::vector<std::uint8_t> cells(static_cast<std::size_t>(n) * n * n, 0);
        for (int z = 0; z < n; ++z)
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x)
                    for (int c = 0; c < 8; ++c) {
                        const int cx = 2 * x + (c & 1), cy = 2 * y + ((c >> 1) & 1), cz = 2 * z + (c >> 2);
                        cells[x + n * (y + static_cast<std::size_t>(n) * z)] |=
                            below[cx + size * (cy + static_cast<std::size_t>(size) * cz)];
                    }
        std::vector<float> gpu(cells.size());
        glGetTextureImage(voxels.occupancy(), level, GL_RED, GL_FLOAT, static_cast<GLsizei>(gpu.size() * sizeof(float)),
                          gpu.data());
        std::size_t wrong = 0;
        for (std::size_t i = 0; i < cells.size(); ++i) {
            wrong += gpu[i] != (cells[i] ? 1.0f : 0.0f);
            (cells[i] ? held : empty) += 1;
        }
        INFO("level " << level);
        CHECK(wrong == 0);
        below = std::move(cells);
        size = n;
    }
    // The box's inside is air: both kinds of cell occur, so the check above means something.
    CHECK(empty > 0);
    CHECK(held > 0);
}

TEST_CASE("empty-space skipping changes no texel: the same lightmap as taking every sample", "[gi][skip]") {
    // Skipped samples read only empty cells, which add nothing to a cone:
    // builtin:cornell (air between walls and blocks; cones leaving through
    // the open front) at two voxel resolutions, in texture space (diffuse,
    // specular, bounces) and per pixel.
    for (int voxels : {32, 64}) {
        BakeOptions o = small_bake(96, voxels);
        o.bounces = 2;
        BakeOptions every = o;
        every.cones.skip_empty = false;
        auto skipping = test::bake_scene(load_scene("builtin:cornell"), o);
        auto taking_all = test::bake_scene(load_scene("builtin:cornell"), every);
        REQUIRE(skipping->lightmap.rgba.size() == taking_all->lightmap.rgba.size());
        INFO(voxels << "^3");
        CHECK(std::memcmp(skipping->lightmap.rgba.data(), taking_all->lightmap.rgba.data(),
                          skipping->lightmap.rgba.size() * sizeof(float)) == 0);

        const Camera camera = choose_camera(skipping->scene, {});
        DirectRenderer renderer(*skipping->gpu, {256});
        renderer.set_output(RenderOutput::Indirect);
        const test::BakedScene& b = *skipping;
        ScreenVctGi skip(b.baker->grid(), b.baker->radiance(), o.cones, b.baker->area_lights());
        ScreenVctGi all(b.baker->grid(), b.baker->radiance(), every.cones, b.baker->area_lights());
        renderer.set_gi(&skip);
        const FloatImage a = renderer.render(camera, 96, 72);
        renderer.set_gi(&all);
        const FloatImage c = renderer.render(camera, 96, 72);
        REQUIRE(a.rgba.size() == c.rgba.size());
        CHECK(std::memcmp(a.rgba.data(), c.rgba.data(), a.rgba.size() * sizeof(float)) == 0);
    }
}

// Oblique cones lift their samples clear of their own surface
// (shaders/gi/cone_trace.glsl): before that, builtin:cornell at 64^2 had a
// relative RMSE against the path-traced reference (64 spp) of 0.97 (1 vs 1
// bounce) and 0.79 (3 vs 16 bounces), 0.76 and 0.71 after; the bounds sit
// a little above the measured errors and below the old ones, so a return of
// the self-seeing cones fails here.
namespace {

// The path-traced reference of a built-in scene at `size`^2 (64 paths a texel).
ReferenceResult reference_at(const std::string& name, int size, int max_bounces = 16) {
    ReferenceOptions ro;
    ro.lightmap = size;
    ro.spp = 64;
    ro.seed = 7;
    ro.max_bounces = max_bounces;
    return test::reference_for(load_scene(name), ro);
}

}  // namespace

TEST_CASE("Cornell box: oblique cones do not see their own surface (error against the reference)", "[gi][accuracy]") {
    const int size = 64;
    const ReferenceResult full = reference_at("builtin:cornell", size);
    const ReferenceResult one = reference_at("builtin:cornell", size, 1);
    BakeOptions o = small_bake(size, 64);
    auto vct1 = test::bake_scene(load_scene("builtin:cornell"), o);
    o.bounces = 3;
    auto vct3 = test::bake_scene(load_scene("builtin:cornell"), o);
    const LightmapError e1 = lightmap_error(vct1->lightmap, one.lightmap, one.valid);
    const LightmapError e3 = lightmap_error(vct3->lightmap, full.lightmap, full.valid);
    std::cout << "accuracy: VCT 1 bounce vs reference 1 bounce relative RMSE " << e1.relative_rmse << ", bias " << e1.bias
              << "; VCT 3 bounces vs reference relative RMSE " << e3.relative_rmse << ", bias " << e3.bias << "\n";
    CHECK(e1.non_finite == 0);
    CHECK(e1.relative_rmse < 0.85);
    CHECK(e3.relative_rmse < 0.75);
}

TEST_CASE("a metal reflects no light diffusely: the glossy box's metal block bakes as a black one", "[gi][accuracy]") {
    // Its base colour is its specular F0, not an albedo: the voxels and the
    // bounces must hold base x (1 - metallic), as the reference and the
    // client's diffuse part do. Before, the block bounced light as white.
    const int size = 64;
    BakeOptions o = small_bake(size, 64);
    o.bounces = 3;
    Scene black = load_scene("builtin:cornell-glossy");
    for (Mesh& m : black.meshes)
        if (m.name == "tall-block") {
            Material dark = black.materials[m.material];
            dark.metallic = 0.0f;
            dark.base_color = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
            m.material = static_cast<int>(black.materials.size());
            black.materials.push_back(dark);
        }
    auto metal = test::bake_scene(load_scene("builtin:cornell-glossy"), o);
    auto dark = test::bake_scene(black, o);
    CHECK(metal->lightmap.rgba == dark->lightmap.rgba);
    // And its light agrees with the reference's.
    const ReferenceResult ref = reference_at("builtin:cornell-glossy", size);
    const LightmapError e = lightmap_error(metal->lightmap, ref.lightmap, ref.valid);
    std::cout << "glossy box: VCT vs reference mean ratio " << e.mean_ratio << ", relative RMSE " << e.relative_rmse << "\n";
    CHECK(e.mean_ratio > 0.8);
    CHECK(e.mean_ratio < 1.2);
}

TEST_CASE("diffuse cones tile the hemisphere with equal solid angle", "[gi]") {
    for (int n : {1, 4, 6, 9, 16}) {
        const std::vector<glm::vec4> cones = diffuse_cone_set(n);
        REQUIRE(cones.size() == std::size_t(n));
        double solid_angle = 0.0;
        for (const glm::vec4& c : cones) {
            CHECK(glm::length(glm::vec3(c)) == Approx(1.0f));
            CHECK(c.z > 0.0f);
            solid_angle += c.w;
        }
        CHECK(solid_angle == Approx(2.0 * 3.14159265));
    }
    ConeOptions six;
    // 6 cones: each cap covers 1/6 of the hemisphere, 1 - cos(half) = 1/6.
    CHECK(std::cos(std::atan(diffuse_cone_tan(six))) == Approx(5.0 / 6.0));
    CHECK_THROWS(diffuse_cone_set(0));
}
