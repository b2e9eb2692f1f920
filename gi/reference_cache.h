// Path-traced references cached on disk, keyed by a hash of everything that
// determines them: the atlased scene (geometry, uv0/uv1, materials, texture
// bytes), its lights, the lightmap resolution, the reference settings and
// the tracer's version. An entry is KEY.exr (the reference as traced: RGB,
// A = SE or -1), KEY.classes.png (the SurfaceClass bits per texel in R) and
// KEY.json (the stats), each written to a temporary file and renamed, the
// JSON last so a complete entry is one that has it. No GL.
#pragma once

#include "gi/reference_tracer.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>

namespace lc {

// Bump whenever the tracer computes something else for the same input.
inline constexpr int kReferenceTracerVersion = 2;

// 16 hex digits. Thread count and progress do not enter it: they do not
// change the output.
std::string reference_cache_key(const Scene& atlased, const ReferenceOptions& options);

// $LIGHTCAST_CACHE_DIR, else $XDG_CACHE_HOME/lightcast/references, else
// ~/.cache/lightcast/references (./.lightcast-cache without $HOME).
std::filesystem::path default_reference_cache_dir();
// The folder a command caches in (--reference-cache / --no-reference-cache):
// none when disabled, else the chosen one, else the default.
std::optional<std::filesystem::path> reference_cache_dir(bool disabled, const std::optional<std::string>& chosen);

// The surface classes beside a reference EXR: REF.classes.png, the
// SurfaceClass bits of gi/lightmap_error.h in R (8-bit, lossless).
std::filesystem::path class_map_path(const std::filesystem::path& reference_exr);
void write_class_map(const std::filesystem::path& path, const std::vector<std::uint8_t>& classes, int size);
// Throws std::runtime_error when the file is not size x size.
std::vector<std::uint8_t> read_class_map(const std::filesystem::path& path, int size);

nlohmann::json reference_stats_json(const ReferenceStats& stats);
ReferenceStats reference_stats_from_json(const nlohmann::json& j);

class ReferenceCache {
public:
    explicit ReferenceCache(std::filesystem::path dir) : dir_(std::move(dir)) {}

    std::filesystem::path image_path(const std::string& key) const { return dir_ / (key + ".exr"); }
    std::filesystem::path classes_path(const std::string& key) const { return class_map_path(image_path(key)); }
    std::filesystem::path stats_path(const std::string& key) const { return dir_ / (key + ".json"); }

    // The stored reference, or nothing when the entry is missing or unreadable.
    std::optional<ReferenceResult> load(const std::string& key) const;
    // Creates the folder; throws std::runtime_error when it cannot write.
    void store(const std::string& key, const ReferenceResult& reference) const;

private:
    std::filesystem::path dir_;
};

// The reference of this atlased scene: from the cache in `cache_dir` when it
// holds it (logs "reference: cache hit PATH"), else traced and stored (logs
// "tracing reference ... (cached to PATH)"). Without a folder it always traces.
ReferenceResult acquire_reference(const Scene& atlased, const ReferenceOptions& options,
                                  const std::optional<std::filesystem::path>& cache_dir);

}  // namespace lc
