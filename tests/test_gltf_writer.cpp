// The atlased scene written as glTF loads back with the same geometry,
// lightmap UVs, materials, lights and cameras.
#include "engine/atlas.h"
#include "engine/gltf_writer.h"
#include "engine/scene_loader.h"
#include "tests/temp_dir.h"

#include <catch2/catch.hpp>

TEST_CASE("an atlased builtin:cornell round-trips through glTF", "[gltf-writer]") {
    lc::test::TempDir dir;
    lc::Scene scene = lc::load_scene("builtin:cornell");
    lc::AtlasOptions options;
    options.resolution = 128;
    const lc::AtlasStats stats = lc::atlas_scene(scene, options);
    REQUIRE(stats.overlapping_texels == 0);
    lc::write_gltf(scene, dir / "cornell.gltf");

    const lc::Scene back = lc::load_gltf(dir / "cornell.gltf");
    REQUIRE(back.meshes.size() == scene.meshes.size());
    CHECK(back.triangle_count() == scene.triangle_count());
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        REQUIRE(back.meshes[m].uv1.size() == scene.meshes[m].uv1.size());
        for (std::size_t v = 0; v < scene.meshes[m].uv1.size(); ++v) {
            CHECK(back.meshes[m].uv1[v].x == scene.meshes[m].uv1[v].x);
            CHECK(back.meshes[m].uv1[v].y == scene.meshes[m].uv1[v].y);
        }
        CHECK(back.meshes[m].positions[0].x == Approx(scene.meshes[m].positions[0].x));
        CHECK(back.materials[back.meshes[m].material].name == scene.materials[scene.meshes[m].material].name);
    }
    // The written TEXCOORD_1 is valid, so a second atlas run keeps it.
    CHECK(lc::uv1_is_valid(back, 128));
    lc::Scene again = back;
    CHECK_FALSE(lc::atlas_scene(again, options).generated);

    const lc::Material& lamp = back.materials[back.meshes.back().material];
    CHECK(lamp.emission().r == Approx(scene.materials[scene.meshes.back().material].emission().r));
    REQUIRE(back.lights.size() == 1);
    CHECK(back.lights[0].type == lc::LightType::Spot);
    CHECK(back.lights[0].position.y == Approx(scene.lights[0].position.y));
    CHECK(back.lights[0].direction.y == Approx(-1.0f).margin(1e-5));
    CHECK(back.lights[0].outer_cone == Approx(scene.lights[0].outer_cone));
    REQUIRE(back.cameras.size() == 1);
    CHECK(back.cameras[0].forward.z == Approx(-1.0f).margin(1e-5));
    CHECK(back.cameras[0].up.y == Approx(1.0f).margin(1e-5));
    CHECK(back.cameras[0].yfov == Approx(scene.cameras[0].yfov));
}
