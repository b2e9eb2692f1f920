// The reference cache (gi/reference_cache): a hit for the same input, a miss
// when anything that determines the reference changes.
#include "engine/atlas.h"
#include "engine/scene_loader.h"
#include "gi/lightmap_error.h"
#include "gi/reference_cache.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <random>

using namespace lc;

namespace {

Scene small_cornell() {
    Scene s = load_scene("builtin:cornell");
    AtlasOptions o;
    o.resolution = 16;
    atlas_scene(s, o);
    return s;
}

ReferenceOptions small_options() {
    ReferenceOptions o;
    o.lightmap = 16;
    o.spp = 4;
    o.max_bounces = 2;
    return o;
}

struct TempDir {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("lc-reference-cache-" + std::to_string(std::random_device{}()));
    ~TempDir() {
        std::error_code ignored;
        std::filesystem::remove_all(path, ignored);
    }
};

}  // namespace

TEST_CASE("reference cache: hit on identical input, miss when a light, material or setting changes", "[reference-gt]") {
    const Scene scene = small_cornell();
    const ReferenceOptions options = small_options();
    const std::string key = reference_cache_key(scene, options);
    CHECK(key.size() == 16);
    CHECK(reference_cache_key(small_cornell(), options) == key);   // deterministic: atlas and all
    ReferenceOptions more_threads = options;
    more_threads.threads = 3;
    CHECK(reference_cache_key(scene, more_threads) == key);        // does not change the output

    Scene brighter = scene;
    brighter.lights.at(0).intensity *= 2.0f;
    Scene redder = scene;
    redder.materials.at(0).base_color.r *= 0.5f;
    Scene moved = scene;
    moved.meshes.at(0).uv1.at(0).x += 1e-3f;
    ReferenceOptions more_spp = options, targeted = options;
    more_spp.spp = 8;
    targeted.target_rel_se = 0.05;
    targeted.max_spp = 64;
    for (const std::string& other : {reference_cache_key(brighter, options), reference_cache_key(redder, options),
                                     reference_cache_key(moved, options), reference_cache_key(scene, more_spp),
                                     reference_cache_key(scene, targeted)})
        CHECK(other != key);

    TempDir dir;
    const ReferenceResult traced = acquire_reference(scene, options, dir.path);
    const ReferenceCache cache(dir.path);
    CHECK(std::filesystem::exists(cache.image_path(key)));
    CHECK(std::filesystem::exists(cache.classes_path(key)));
    CHECK(std::filesystem::exists(cache.stats_path(key)));
    for (const auto& entry : std::filesystem::directory_iterator(dir.path))
        CHECK(entry.path().filename().string().rfind(".tmp", 0) != 0);   // no temporary left

    const std::optional<ReferenceResult> hit = cache.load(key);
    REQUIRE(hit);
    CHECK(hit->lightmap.rgba == traced.lightmap.rgba);
    CHECK(hit->valid == traced.valid);
    CHECK(hit->classes == traced.classes);
    CHECK(hit->stats.seconds == traced.stats.seconds);   // the stats as traced
    CHECK(hit->stats.mean_relative_std_error == traced.stats.mean_relative_std_error);
    CHECK(hit->stats.spp_mean == traced.stats.spp_mean);
    CHECK(acquire_reference(scene, options, dir.path).lightmap.rgba == traced.lightmap.rgba);

    // An entry whose class map predates the enclosure classes: a hit derives
    // them again and rewrites the map.
    REQUIRE(class_map_has_enclosure(traced.classes));
    std::vector<std::uint8_t> old_classes = traced.classes;
    for (std::uint8_t& c : old_classes) c &= std::uint8_t(~(kSurfaceEnclosed | kSurfaceNotEnclosed));
    write_class_map(cache.classes_path(key), old_classes, options.lightmap);
    CHECK(cache.load(key)->classes == old_classes);
    CHECK(acquire_reference(scene, options, dir.path).classes == traced.classes);
    CHECK(cache.load(key)->classes == traced.classes);

    CHECK_FALSE(cache.load(reference_cache_key(brighter, options)));
    CHECK_FALSE(cache.load(reference_cache_key(redder, options)));
    // A damaged entry is a miss, not an error.
    std::filesystem::resize_file(cache.image_path(key), 10);
    CHECK_FALSE(cache.load(key));
}

TEST_CASE("reference cache: the default folder follows the environment", "[reference-gt]") {
    CHECK(reference_cache_dir(true, std::string("x")) == std::nullopt);
    CHECK(reference_cache_dir(false, std::string("some/dir")) == std::filesystem::path("some/dir"));
    CHECK(reference_cache_dir(false, std::nullopt) == default_reference_cache_dir());
    const std::string path = default_reference_cache_dir().string();
    CHECK((std::getenv("LIGHTCAST_CACHE_DIR") || path.find("lightcast/references") != std::string::npos));
}
