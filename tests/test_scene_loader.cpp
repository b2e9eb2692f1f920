// The glTF loader on good and bad files written by the tests themselves.
#include "engine/scene_loader.h"
#include "tests/gltf_fixture.h"
#include "tests/temp_dir.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <limits>

using lc::test::GltfFixture;
using lc::test::json;
using lc::test::TempDir;

namespace {

constexpr int kFloat = 5126, kU8 = 5121, kU16 = 5123, kU32 = 5125;

// Expects a SceneError whose message names the file and contains `needle`.
void require_scene_error(const std::filesystem::path& path, const std::string& needle) {
    try {
        lc::load_gltf(path);
        FAIL("expected a SceneError containing '" << needle << "'");
    } catch (const lc::SceneError& e) {
        const std::string what = e.what();
        INFO(what);
        CHECK(what.find(path.filename().string()) != std::string::npos);
        CHECK(what.find(needle) != std::string::npos);
    }
}

bool any_warning_contains(const lc::LoadReport& r, const std::string& needle) {
    for (const std::string& w : r.warnings)
        if (w.find(needle) != std::string::npos) return true;
    return false;
}

GltfFixture quad_with_indices(int component_type) {
    GltfFixture f;
    const int pos = f.positions({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
    int idx = -1;
    if (component_type == kU8) idx = f.accessor(std::vector<std::uint8_t>{0, 1, 2, 0, 2, 3}, "SCALAR", kU8, 6);
    if (component_type == kU16) idx = f.accessor(std::vector<std::uint16_t>{0, 1, 2, 0, 2, 3}, "SCALAR", kU16, 6);
    if (component_type == kU32) idx = f.accessor(std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}, "SCALAR", kU32, 6);
    f.add_mesh_node(pos, idx);
    return f;
}

}  // namespace

TEST_CASE("a non-indexed triangle loads with generated flat normals", "[loader]") {
    TempDir dir;
    GltfFixture f;
    f.add_triangle();
    const lc::Scene s = lc::load_gltf(f.write(dir.path()));
    REQUIRE(s.meshes.size() == 1);
    REQUIRE(s.triangle_count() == 1);
    for (const glm::vec3& n : s.meshes[0].normals) CHECK(n.z == Approx(1.0f));
    CHECK(s.meshes[0].uv0.empty());
    CHECK(s.materials.size() == 1);  // the default material
    CHECK(s.meshes[0].material == 0);
}

TEST_CASE("u8, u16 and u32 indices all load", "[loader]") {
    TempDir dir;
    for (int type : {kU8, kU16, kU32}) {
        GltfFixture f = quad_with_indices(type);
        const lc::Scene s = lc::load_gltf(f.write(dir.path(), "quad" + std::to_string(type)));
        CHECK(s.triangle_count() == 2);
    }
}

TEST_CASE("node hierarchy transforms compose parent * child", "[loader]") {
    TempDir dir;
    GltfFixture f;
    f.add_triangle({{"translation", {0.0, 1.0, 0.0}}});
    // Make the mesh node a child of a scaled, translated parent.
    f.doc["nodes"].push_back({{"translation", {1.0, 0.0, 0.0}}, {"scale", {2.0, 2.0, 2.0}}, {"children", {0}}});
    f.doc["scenes"][0]["nodes"] = {1};
    const lc::Scene s = lc::load_gltf(f.write(dir.path()));
    REQUIRE(s.meshes.size() == 1);
    const glm::vec3 p0 = s.meshes[0].positions[0];  // local (0,0,0) -> child (0,1,0) -> parent (1,2,0)
    CHECK(p0.x == Approx(1.0f));
    CHECK(p0.y == Approx(2.0f));
    const glm::vec3 p1 = s.meshes[0].positions[1];  // local (1,0,0) -> (1,1,0) -> (3,2,0)
    CHECK(p1.x == Approx(3.0f));
}

TEST_CASE("a mirroring transform keeps front faces and normals outward", "[loader]") {
    TempDir dir;
    GltfFixture f;
    const int pos = f.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
    const int nrm = f.accessor(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1}, "VEC3", kFloat, 3);
    f.add_mesh_node(pos, -1, {{"scale", {-1.0, 1.0, 1.0}}});
    f.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = nrm;
    const lc::Scene s = lc::load_gltf(f.write(dir.path()));
    const lc::Mesh& m = s.meshes[0];
    const glm::vec3 geometric = glm::cross(m.positions[m.indices[1]] - m.positions[m.indices[0]],
                                           m.positions[m.indices[2]] - m.positions[m.indices[0]]);
    CHECK(geometric.z > 0.0f);
    CHECK(m.normals[0].z == Approx(1.0f));
}

TEST_CASE("instanced meshes become separate world-space meshes", "[loader]") {
    TempDir dir;
    GltfFixture f;
    f.add_triangle();
    f.doc["nodes"].push_back({{"mesh", 0}, {"translation", {5.0, 0.0, 0.0}}});
    f.doc["scenes"][0]["nodes"].push_back(1);
    const lc::Scene s = lc::load_gltf(f.write(dir.path()));
    REQUIRE(s.meshes.size() == 2);
    CHECK(s.meshes[1].positions[0].x == Approx(5.0f));
}

TEST_CASE("embedded base64 buffers and .glb files load", "[loader]") {
    TempDir dir;
    GltfFixture f = quad_with_indices(kU16);
    const lc::Scene glb = lc::load_gltf(f.write_glb(dir.path()));
    CHECK(glb.triangle_count() == 2);

    // Same data as a data: URI.
    static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string b64;
    const auto& bin = f.bin;
    for (std::size_t i = 0; i < bin.size(); i += 3) {
        const unsigned v = (static_cast<unsigned char>(bin[i]) << 16) |
                           (i + 1 < bin.size() ? static_cast<unsigned char>(bin[i + 1]) << 8 : 0) |
                           (i + 2 < bin.size() ? static_cast<unsigned char>(bin[i + 2]) : 0);
        b64 += alphabet[(v >> 18) & 63];
        b64 += alphabet[(v >> 12) & 63];
        b64 += i + 1 < bin.size() ? alphabet[(v >> 6) & 63] : '=';
        b64 += i + 2 < bin.size() ? alphabet[v & 63] : '=';
    }
    json d = f.doc;
    d["buffers"] = json::array({{{"uri", "data:application/octet-stream;base64," + b64}, {"byteLength", bin.size()}}});
    std::ofstream(dir / "embedded.gltf") << d.dump();
    CHECK(lc::load_gltf(dir / "embedded.gltf").triangle_count() == 2);
}

TEST_CASE("triangle strips and fans become triangle lists", "[loader]") {
    TempDir dir;
    for (int mode : {5, 6}) {
        GltfFixture f;
        f.add_mesh_node(f.positions({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}));
        f.doc["meshes"][0]["primitives"][0]["mode"] = mode;
        const lc::Scene s = lc::load_gltf(f.write(dir.path(), "m" + std::to_string(mode)));
        CHECK(s.triangle_count() == 2);
    }
}

TEST_CASE("materials, UV sets, lights and cameras are read", "[loader]") {
    TempDir dir;
    GltfFixture f;
    const int pos = f.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
    const int uv0 = f.accessor(std::vector<float>{0, 0, 1, 0, 0, 1}, "VEC2", kFloat, 3);
    const int uv1 = f.accessor(std::vector<float>{0.1f, 0.1f, 0.5f, 0.1f, 0.1f, 0.5f}, "VEC2", kFloat, 3);
    f.add_mesh_node(pos);
    f.doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = uv0;
    f.doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_1"] = uv1;
    f.doc["meshes"][0]["primitives"][0]["material"] = 0;
    f.doc["materials"] = {{{"name", "lamp"},
                           {"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.25, 1.0, 0.75}},
                                                     {"metallicFactor", 0.5}, {"roughnessFactor", 0.25},
                                                     {"baseColorTexture", {{"index", 0}}}}},
                           {"emissiveFactor", {1.0, 0.5, 0.0}},
                           {"alphaMode", "MASK"}, {"alphaCutoff", 0.3}, {"doubleSided", true},
                           {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 17.0}}}}}}};
    f.doc["images"] = {{{"uri", "missing-texture.png"}}};
    f.doc["textures"] = {{{"source", 0}}};
    f.doc["extensions"]["KHR_lights_punctual"]["lights"] = {
        {{"type", "spot"}, {"intensity", 12.0}, {"color", {1.0, 0.5, 0.25}},
         {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.6}}}},
        {{"type", "directional"}, {"intensity", 3.0}}};
    // The spot sits at (0,2,0) and, rotated -90 degrees about x, points down -y.
    const double h = std::sqrt(0.5);
    f.doc["nodes"].push_back({{"translation", {0.0, 2.0, 0.0}}, {"rotation", {-h, 0.0, 0.0, h}},
                              {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
    f.doc["nodes"].push_back({{"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
    f.doc["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 0.7}, {"znear", 0.1}}}}};
    f.doc["nodes"].push_back({{"camera", 0}, {"translation", {0.0, 0.0, 4.0}}});
    f.doc["scenes"][0]["nodes"] = {0, 1, 2, 3};

    lc::LoadReport report;
    const lc::Scene s = lc::load_gltf(f.write(dir.path()), &report);
    const lc::Material& m = s.materials[s.meshes[0].material];
    CHECK(m.name == "lamp");
    CHECK(m.base_color.g == Approx(0.25f));
    CHECK(m.metallic == Approx(0.5f));
    CHECK(m.roughness == Approx(0.25f));
    CHECK(m.emission().r == Approx(17.0f));
    CHECK(m.alpha_mode == lc::AlphaMode::Mask);
    CHECK(m.alpha_cutoff == Approx(0.3f));
    CHECK(m.double_sided);
    CHECK(m.base_color_image == -1);   // missing texture: factor only, with a warning
    CHECK(any_warning_contains(report, "missing-texture.png"));
    REQUIRE(s.meshes[0].uv0.size() == 3);
    REQUIRE(s.meshes[0].uv1.size() == 3);
    CHECK(s.meshes[0].uv1[1].x == Approx(0.5f));

    REQUIRE(s.lights.size() == 2);
    CHECK(s.lights[0].type == lc::LightType::Spot);
    CHECK(s.lights[0].position.y == Approx(2.0f));
    CHECK(s.lights[0].direction.y == Approx(-1.0f).margin(1e-5));
    CHECK(s.lights[0].intensity == Approx(12.0f));
    CHECK(s.lights[0].outer_cone == Approx(0.6f));
    CHECK(s.lights[1].type == lc::LightType::Directional);
    CHECK(s.lights[1].direction.z == Approx(-1.0f));
    REQUIRE(s.cameras.size() == 1);
    CHECK(s.cameras[0].position.z == Approx(4.0f));
    CHECK(s.cameras[0].forward.z == Approx(-1.0f));
    CHECK(s.cameras[0].yfov == Approx(0.7f));
}

TEST_CASE("a file that is not glTF gets one clear error", "[loader][bad-input]") {
    TempDir dir;
    std::ofstream(dir / "garbage.gltf") << "this is not json {";
    require_scene_error(dir / "garbage.gltf", "not a readable glTF");
    std::ofstream(dir / "wrong.gltf") << R"({"hello": "world"})";
    require_scene_error(dir / "wrong.gltf", "glTF");
    require_scene_error(dir / "absent.gltf", "no such file");
    std::ofstream(dir / "bad.glb", std::ios::binary) << "glTF\x02\0\0\0garbage";
    require_scene_error(dir / "bad.glb", "not a readable glTF");
}

TEST_CASE("missing and truncated buffers are errors", "[loader][bad-input]") {
    TempDir dir;
    GltfFixture f;
    f.add_triangle();
    const auto path = f.write(dir.path());
    std::filesystem::resize_file(dir / "scene.bin", 20);   // the triangle needs 36 bytes
    require_scene_error(path, "scene.bin");
    std::filesystem::remove(dir / "scene.bin");
    require_scene_error(path, "scene.bin");
}

TEST_CASE("out-of-range indices name the primitive and the index", "[loader][bad-input]") {
    TempDir dir;
    GltfFixture f;
    const int pos = f.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
    const int idx = f.accessor(std::vector<std::uint16_t>{0, 1, 7}, "SCALAR", kU16, 3);
    f.add_mesh_node(pos, idx);
    require_scene_error(f.write(dir.path()), "index 7");
}

TEST_CASE("accessors past their buffer view or buffer are errors", "[loader][bad-input]") {
    TempDir dir;
    {
        GltfFixture f;
        f.add_triangle();
        f.doc["accessors"][0]["count"] = 1000;
        require_scene_error(f.write(dir.path(), "count"), "run past buffer view");
    }
    {
        GltfFixture f;
        f.add_triangle();
        f.doc["bufferViews"][0]["byteLength"] = 4000;
        f.doc["accessors"][0]["count"] = 300;
        require_scene_error(f.write(dir.path(), "view"), "buffer");
    }
    {
        GltfFixture f;
        f.add_triangle();
        f.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 9;
        require_scene_error(f.write(dir.path(), "accessor"), "accessor 9");
    }
}

TEST_CASE("NaN and Inf vertices are dropped with a warning", "[loader][bad-input]") {
    TempDir dir;
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    GltfFixture f;
    f.add_mesh_node(f.positions({0, 0, 0, 1, 0, 0, 0, 1, 0,  nan, 0, 0, 1, 0, 0, 0, 1, 0,  0, inf, 0, 1, 0, 0, 0, 1, 0}));
    lc::LoadReport report;
    const lc::Scene s = lc::load_gltf(f.write(dir.path()), &report);
    CHECK(s.triangle_count() == 1);
    CHECK(report.dropped_triangles == 2);
    CHECK(any_warning_contains(report, "NaN/Inf"));
    for (const glm::vec3& p : s.meshes[0].positions) CHECK(std::isfinite(p.x + p.y + p.z));

    GltfFixture all_bad;
    all_bad.add_mesh_node(all_bad.positions({nan, 0, 0, 1, 0, 0, 0, 1, 0}));
    require_scene_error(all_bad.write(dir.path(), "allnan"), "no triangles");
}

TEST_CASE("degenerate and zero-area triangles are dropped, the rest kept", "[loader][bad-input]") {
    TempDir dir;
    GltfFixture f;
    const int pos = f.positions({0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0});
    // triangle 2 repeats an index; triangle 3 is collinear (zero area).
    const int idx = f.accessor(std::vector<std::uint16_t>{0, 1, 2, 0, 0, 1, 0, 1, 3}, "SCALAR", kU16, 9);
    f.add_mesh_node(pos, idx);
    lc::LoadReport report;
    const lc::Scene s = lc::load_gltf(f.write(dir.path()), &report);
    CHECK(s.triangle_count() == 1);
    CHECK(report.dropped_triangles == 2);
    CHECK(any_warning_contains(report, "degenerate"));
}

TEST_CASE("recursive and shared node graphs are errors, not hangs", "[loader][bad-input]") {
    TempDir dir;
    {
        GltfFixture f;
        f.add_triangle({{"children", {1}}});
        f.doc["nodes"].push_back({{"children", {0}}});
        require_scene_error(f.write(dir.path(), "cycle"), "recursive");
    }
    {
        GltfFixture f;
        f.add_triangle({{"children", {0}}});
        require_scene_error(f.write(dir.path(), "self"), "recursive");
    }
    {
        // A diamond: exponential instancing if followed naively.
        GltfFixture f;
        f.add_triangle();
        f.doc["nodes"].push_back({{"children", {0}}});
        f.doc["nodes"].push_back({{"children", {0}}});
        f.doc["scenes"][0]["nodes"] = {1, 2};
        require_scene_error(f.write(dir.path(), "diamond"), "two parents");
    }
    {
        GltfFixture f;
        f.add_triangle({{"children", {42}}});
        require_scene_error(f.write(dir.path(), "child"), "child 42");
    }
}

TEST_CASE("a scene without triangles and unknown references are errors", "[loader][bad-input]") {
    TempDir dir;
    {
        GltfFixture f;
        require_scene_error(f.write(dir.path(), "empty"), "no triangles");
    }
    {
        GltfFixture f;
        f.add_triangle();
        f.doc["nodes"][0]["mesh"] = 3;
        require_scene_error(f.write(dir.path(), "mesh"), "mesh 3");
    }
    {
        GltfFixture f;
        f.add_triangle();
        f.doc["meshes"][0]["primitives"][0]["material"] = 5;
        require_scene_error(f.write(dir.path(), "material"), "material 5");
    }
}

TEST_CASE("builtin:cornell has the classic layout", "[loader][builtin]") {
    const lc::Scene s = lc::load_scene("builtin:cornell");
    CHECK(s.source == "builtin:cornell");
    REQUIRE(s.lights.size() == 1);
    REQUIRE(s.cameras.size() == 1);
    const lc::Bounds b = s.bounds();
    CHECK(b.min.y == Approx(0.0f));
    CHECK(s.lights[0].position.y < b.max.y);        // just under the ceiling
    CHECK(s.lights[0].position.y > b.max.y - 0.1f);
    auto material_of = [&](const std::string& mesh) {
        for (const lc::Mesh& m : s.meshes)
            if (m.name == mesh) return s.materials[m.material];
        FAIL("no mesh " << mesh);
        return lc::Material{};
    };
    const lc::Material left = material_of("left"), right = material_of("right"), floor = material_of("floor");
    CHECK(left.base_color.r > 2.0f * left.base_color.g);     // red on the left (x < 0)
    CHECK(right.base_color.g > 2.0f * right.base_color.r);   // green on the right
    CHECK(floor.base_color.r == Approx(floor.base_color.g)); // white floor
    for (const lc::Mesh& m : s.meshes)
        if (m.name == "left") CHECK(m.positions[0].x < 0.0f);
    // The camera looks in through the open +z side.
    CHECK(s.cameras[0].position.z > b.max.z);
    CHECK(s.cameras[0].forward.z < -0.99f);
    CHECK_THROWS_AS(lc::load_scene("builtin:nope"), lc::SceneError);
}
