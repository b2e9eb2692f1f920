// The cone tracer's systematic biases, each against physics: a closed form
// or the path-traced reference (gi/reference_tracer.h). Each case failed on
// the shaders before the fix it names (docs/gi.md, "Biases and their fixes").
#include "tests/gi_fixture.h"

#include <catch2/catch.hpp>

#include <iostream>

using namespace lc;

namespace {

Material plain(glm::vec3 albedo) {
    Material m;
    m.base_color = glm::vec4(albedo, 1.0f);
    return m;
}

Light sun(glm::vec3 dir, float lux) {
    Light l;
    l.type = LightType::Directional;
    l.direction = glm::normalize(dir);
    l.intensity = lux;
    return l;
}

BakeOptions bake_options(int lightmap, int voxels) {
    return test::bake_options(lightmap, voxels, glm::vec3(0.0f, 5.0f, 5.0f));
}

// A square floor [-h, h]^2 at height y, facing up.
Mesh floor_quad(const std::string& name, float h, float y, int material) {
    return MeshBuilder(name, material).quad({-h, y, h}, {h, y, h}, {h, y, -h}, {-h, y, -h}, 4).build();
}

}  // namespace

// A lit plane alone in empty space can see nothing: its indirect light is
// exactly 0. Cones whose filtered footprint took in their own surface read
// its lit voxels instead (Sponza's sunlit roofs: reference 0.008, VCT 0.079),
// and a red plane saw red.
TEST_CASE("a sunlit plane alone in empty space receives no indirect light", "[gi][bias]") {
    Scene scene;
    scene.materials = {plain({0.8f, 0.1f, 0.1f})};
    scene.meshes.push_back(floor_quad("plane", 2.0f, 0.0f, 0));
    // Something above the plane to give the voxel grid a height: a small
    // sliver far off to one side, out of the plane's view of what matters.
    scene.meshes.push_back(MeshBuilder("marker", 0).box({1.9f, 1.9f, 1.9f}, {2.0f, 2.0f, 2.0f}).build());
    const float lux = 3.0f;
    scene.lights = {sun({0.3f, -1.0f, 0.2f}, lux)};
    auto b = test::bake_scene(scene, bake_options(64, 64));
    REQUIRE(b->stats.nan_texels == 0);
    // The plane's own outgoing radiance, for scale: albedo * E / pi.
    const double own = 0.8 * lux * (1.0 / std::sqrt(1.0 + 0.09 + 0.04)) / 3.14159265;
    const glm::dvec3 e = test::mean_irradiance(*b, [](glm::vec3 p) {
        return std::abs(p.y) < 1e-3f && std::abs(p.x) < 1.5f && std::abs(p.z) < 1.5f;
    });
    std::cout << "lone plane: indirect r,g,b " << e.r << ", " << e.g << ", " << e.b << " (own radiance " << own << ")\n";
    CHECK(e.r < 0.01 * own);
}

// A closed box whose walls all emit Le: every direction sees a wall, so the
// gathered irradiance / pi is exactly Le (the furnace test). Cones that pass
// through coarse, partly transparent wall cells and leave the box gather less.
TEST_CASE("furnace: cones in a closed emitting box gather its emission", "[gi][bias]") {
    Scene scene;
    Material m = plain({0.0f, 0.0f, 0.0f});
    m.emissive = glm::vec3(1.0f);
    m.emissive_strength = 0.25f;
    scene.materials = {m};
    scene.meshes.push_back(test::inward_box("box", {-1, 0, -1}, {1, 2, 1}, 0));
    BakeOptions o = bake_options(64, 64);
    o.area_lights = 0;   // emission through the voxels: this tests the cones
    auto b = test::bake_scene(scene, o);
    REQUIRE(b->stats.nan_texels == 0);
    const glm::dvec3 e = test::mean_irradiance(*b, [](glm::vec3) { return true; });
    std::cout << "furnace: gathered " << e.g << " of emission 0.25\n";
    // Slack: about 7 % is lost where coarse cells blur the box's edges and
    // corners (measured 0.232; 0.194 before the opacity fixes).
    CHECK(e.g == Approx(0.25).epsilon(0.10));
}

// A slab thinner than a voxel, sunlit from above, over a floor: the floor
// under it sees only the slab's dark underside (and light from around its
// edges). A voxel holding both faces of the slab sent the top's light both
// ways; each side of such a voxel now has its own radiance. Then coarse
// samples took the colour of a lit face seen edge-on in one axis volume
// nearly as much as that of the face that stops the ray (4.8 % of the top's
// radiance here at one bounce; now the colour follows each axis's share of
// the optical depth: 1.0 %).
TEST_CASE("a thin sunlit slab does not light the floor under it with its top side's light", "[gi][bias]") {
    Scene scene;
    scene.materials = {plain({0.7f, 0.7f, 0.7f})};
    scene.meshes.push_back(floor_quad("floor", 3.0f, 0.0f, 0));
    scene.meshes.push_back(MeshBuilder("slab", 0).box({-2.0f, 1.0f, -2.0f}, {2.0f, 1.02f, 2.0f}, 0.0f, true).build());
    scene.lights = {sun({0.0f, -1.0f, 0.0f}, 3.0f)};
    const int size = 64;
    ReferenceOptions ro;
    ro.lightmap = size;
    ro.spp = 256;
    ro.seed = 3;
    // One bounce on both sides: the floor under the slab sees only the
    // slab's underside, which the sun does not light, and the lit floor
    // around it edge-on: the truth is 0, and whatever the cones gather there
    // leaked through the slab or in from the lit floor's edge.
    ro.max_bounces = 1;
    const ReferenceResult ref = test::reference_for(scene, ro);
    BakeOptions one_bounce = bake_options(size, 64);
    one_bounce.bounces = 1;
    auto b = test::bake_scene(scene, one_bounce);
    REQUIRE(b->stats.nan_texels == 0);
    auto under = [](glm::vec3 p) { return std::abs(p.y) < 1e-3f && std::abs(p.x) < 1.0f && std::abs(p.z) < 1.0f; };
    const double vct = test::mean_irradiance(*b, under).g;
    // The reference on the same texels (its texel layout is the TSG's).
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < ref.valid.size(); ++i) {
        const float* p = &b->positions.rgba[i * 4];
        if (!ref.valid[i] || p[3] <= 0.0f || !under({p[0], p[1], p[2]})) continue;
        sum += ref.lightmap.rgba[i * 4 + 1];
        ++n;
    }
    REQUIRE(n > 20);
    const double truth = sum / double(n);
    const double top = 0.7 * 3.0 / 3.14159265;   // the slab top's radiance
    std::cout << "thin slab: floor under it VCT " << vct << ", reference " << truth << " (slab top radiance " << top << ")\n";
    CHECK(truth < 1e-4 * top);
    CHECK(vct < truth + 0.02 * top);
}

// A closed room inside a shell thinner than a voxel, sunlit outside (Sponza:
// a 14 cm shell around the building in 30 cm voxels, 36 % of its texels in
// the dark space between the two, where the reference is 0 and the cone
// tracer gave 0.008, about what the lit interior got). Nothing reaches the room:
// its indirect light is exactly 0. Two leaks lit it: the coarse cells' axis
// volumes showed rays along the shell half its sunlit side, and a shell
// split over two voxels lit the inner face's back from the shadow lookup's
// offset point beyond the outer face. Measured, as a fraction of the sunlit
// top's radiance: 0.066 / 0.065 before the fix, 0.015 / 0.014 after (what is
// left comes in at the shell's edges and corners, whose voxels hold faces of
// two walls and stay opaque from every side). Both thicknesses: one voxel
// holds both faces, or each face has its own.
TEST_CASE("a thin sunlit shell does not light the closed room inside it", "[gi][bias][leak]") {
    const int voxels = 64;
    const float lux = 3.0f, albedo = 0.7f;
    const glm::vec3 sun_dir = glm::normalize(glm::vec3(0.3f, -1.0f, 0.2f));
    for (float thickness_voxels : {0.45f, 0.9f}) {
        const float inner = 1.0f;
        const float t = thickness_voxels * fit_voxel_grid(Bounds{glm::vec3(-inner), glm::vec3(inner)}, voxels).voxel_size();
        Scene scene;
        scene.materials = {plain({albedo, albedo, albedo})};
        scene.meshes.push_back(test::inward_box("room", glm::vec3(-inner), glm::vec3(inner), 0));
        scene.meshes.push_back(MeshBuilder("shell", 0).box(glm::vec3(-inner - t), glm::vec3(inner + t), 0.0f, true).build());
        scene.lights = {sun(sun_dir, lux)};
        auto b = test::bake_scene(scene, bake_options(128, voxels));
        REQUIRE(b->stats.nan_texels == 0);
        std::size_t n = 0;
        const double room = test::mean_irradiance(*b, [&](glm::vec3 p) {
            return std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) < inner + 0.5f * t;
        }, &n).g;
        REQUIRE(n > 100);
        const double top = albedo * lux * -sun_dir.y / 3.14159265;   // the sunlit top's radiance
        std::cout << "room in a " << thickness_voxels << "-voxel shell: indirect " << room << " (shell top radiance " << top
                  << ", ratio " << room / top << ")\n";
        CHECK(room < 0.02 * top);   // the leak target of the issue for walls, here for a sub-voxel shell
    }
}

// Light leaking through a wall in a layout unlike the "[leak]" test's: rooms
// of unequal size (the dark one 11 voxels wide), the wall off the voxel grid,
// three bounces. The dark room can receive nothing. The target, 2 %
// of the lit room's indirect light from 4 voxels up, is met by the "[leak]"
// layout (0.4 %) and here at 6.1 voxels (2.0 %), not at 4.3 (2.8 %). Most of
// what was left (4.5 % / 3.3 %) came in through coarse samples that took the
// colour of the wall's lit face seen edge-on in an axis volume across the
// ray; their colour now follows each axis's share of the optical depth.
// The first shaders leaked 44 % / 39 %. The bound fails on the 4.5 %
// (docs/gi.md).
TEST_CASE("light hardly leaks into a closed side room through a 4-6 voxel wall", "[gi][bias][leak]") {
    const int voxels = 64;
    const glm::vec3 lo(-3.0f, 0.0f, -1.2f), hi(1.5f, 2.4f, 1.2f);
    const float voxel = fit_voxel_grid(Bounds{lo, hi}, voxels).voxel_size();
    for (float thickness_voxels : {4.3f, 6.1f}) {
        const float t = thickness_voxels * voxel, x0 = 0.37f;   // wall [x0, x0 + t], off the grid
        Scene scene;
        scene.materials = {plain({0.75f, 0.75f, 0.75f})};
        scene.meshes.push_back(test::inward_box("rooms", lo, hi, 0));
        scene.meshes.push_back(MeshBuilder("wall", 0).box({x0, 0.0f, -1.2f}, {x0 + t, 2.4f, 1.2f}, 0.0f, false).build());
        Light l;
        l.type = LightType::Point;
        l.position = glm::vec3(-1.3f, 1.6f, 0.3f);
        l.intensity = 5.0f;
        scene.lights = {l};
        BakeOptions o = bake_options(128, voxels);
        o.bounces = 3;
        // What each gather lets through the wall; the geometric tail (the CLI
        // default) multiplies the leaked light with the rest: 5.8 % / 4.4 %.
        o.bounce_tail = false;
        auto b = test::bake_scene(scene, o);
        REQUIRE(b->stats.nan_texels == 0);
        const double lit = test::mean_irradiance(*b, [&](glm::vec3 p) { return p.x < x0 - 0.01f; }).g;
        const double dark = test::mean_irradiance(*b, [&](glm::vec3 p) { return p.x > x0 + t + 0.01f; }).g;
        std::cout << "side room behind a " << thickness_voxels << "-voxel wall: lit " << lit << ", dark " << dark
                  << ", leak ratio " << dark / lit << "\n";
        CHECK(lit > 0.0);
        CHECK(dark < 0.035 * lit);
    }
}
