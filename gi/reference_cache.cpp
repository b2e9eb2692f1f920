#include "gi/reference_cache.h"

#include "engine/log.h"
#include "gi/lightmap_error.h"

#include <cstdlib>
#include <fstream>
#include <random>
#include <type_traits>

namespace lc {
namespace {

// FNV-1a, 64 bits: the key only has to tell inputs apart, not resist attacks.
class Hasher {
public:
    void bytes(const void* data, std::size_t size) {
        const auto* p = static_cast<const std::uint8_t*>(data);
        for (std::size_t i = 0; i < size; ++i) h_ = (h_ ^ p[i]) * 0x100000001B3ULL;
    }
    template <class T>
    void value(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        bytes(&v, sizeof v);
    }
    // The length first, so adjacent arrays cannot trade elements.
    template <class T>
    void array(const std::vector<T>& v) {
        value(v.size());
        if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
    }
    std::string hex() const {
        char out[17];
        std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h_));
        return out;
    }

private:
    std::uint64_t h_ = 0xCBF29CE484222325ULL;
};

void hash_scene(Hasher& h, const Scene& s) {
    h.value(s.meshes.size());
    for (const Mesh& m : s.meshes) {
        h.value(m.material);
        h.array(m.positions);
        h.array(m.normals);
        h.array(m.uv0);
        h.array(m.uv1);
        h.array(m.indices);
    }
    h.value(s.materials.size());
    for (const Material& m : s.materials) {
        h.value(m.base_color);
        h.value(m.base_color_image);
        h.value(m.metallic);
        h.value(m.roughness);
        h.value(m.emissive);
        h.value(m.emissive_strength);
        h.value(m.alpha_mode);
        h.value(m.alpha_cutoff);
        h.value(m.double_sided);
    }
    h.value(s.images.size());
    for (const Image& i : s.images) {
        h.value(i.width);
        h.value(i.height);
        h.array(i.rgba);
    }
    h.value(s.lights.size());
    for (const Light& l : s.lights) {
        h.value(l.type);
        h.value(l.position);
        h.value(l.direction);
        h.value(l.color);
        h.value(l.intensity);
        h.value(l.range);
        h.value(l.inner_cone);
        h.value(l.outer_cone);
    }
}

// A sibling of `path` with the same extension, renamed over it when complete.
std::filesystem::path temporary_for(const std::filesystem::path& path) {
    static thread_local std::mt19937_64 random{std::random_device{}()};
    return path.parent_path() / cat(".tmp-", std::hex, random(), "-", path.filename().string());
}

template <class Write>
void write_atomically(const std::filesystem::path& path, Write write) {
    const std::filesystem::path tmp = temporary_for(path);
    try {
        write(tmp);
        std::filesystem::rename(tmp, path);
    } catch (...) {
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw;
    }
}

}  // namespace

std::filesystem::path class_map_path(const std::filesystem::path& reference_exr) {
    std::filesystem::path p = reference_exr;
    return p.replace_extension(".classes.png");
}

void write_class_map(const std::filesystem::path& path, const std::vector<std::uint8_t>& classes, int size) {
    ByteImage img;
    img.width = img.height = size;
    img.rgba.assign(std::size_t(size) * size * 4, 255);
    for (std::size_t i = 0; i < classes.size() && i < std::size_t(size) * size; ++i)
        img.rgba[4 * i] = img.rgba[4 * i + 1] = img.rgba[4 * i + 2] = classes[i];
    write_png(path, img);
}

std::vector<std::uint8_t> read_class_map(const std::filesystem::path& path, int size) {
    const ByteImage img = read_png(path);
    if (img.width != size || img.height != size)
        throw std::runtime_error(cat(path.string(), " is ", img.width, "x", img.height, ", expected ", size, "x", size));
    std::vector<std::uint8_t> classes(std::size_t(size) * size);
    for (std::size_t i = 0; i < classes.size(); ++i) classes[i] = img.rgba[4 * i];
    return classes;
}

std::string reference_cache_key(const Scene& atlased, const ReferenceOptions& o) {
    Hasher h;
    h.value(kReferenceTracerVersion);
    h.value(o.lightmap);
    h.value(o.spp);
    h.value(o.target_rel_se > 0.0 ? std::max(o.max_spp, o.spp) : o.spp);   // what the cap means
    h.value(o.target_rel_se);
    h.value(o.max_bounces);
    h.value(o.roulette_from);
    h.value(o.seed);
    hash_scene(h, atlased);
    return h.hex();
}

std::filesystem::path default_reference_cache_dir() {
    if (const char* dir = std::getenv("LIGHTCAST_CACHE_DIR"); dir && *dir) return dir;
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
        return std::filesystem::path(xdg) / "lightcast" / "references";
    if (const char* home = std::getenv("HOME"); home && *home)
        return std::filesystem::path(home) / ".cache" / "lightcast" / "references";
    return ".lightcast-cache";
}

std::optional<std::filesystem::path> reference_cache_dir(bool disabled, const std::optional<std::string>& chosen) {
    if (disabled) return std::nullopt;
    if (chosen) return std::filesystem::path(*chosen);
    return default_reference_cache_dir();
}

nlohmann::json reference_stats_json(const ReferenceStats& s) {
    return {{"lightmap", s.lightmap},
            {"spp", s.spp},
            {"max_spp", s.max_spp},
            {"target_rel_se", s.target_rel_se},
            {"spp_min", s.spp_min},
            {"spp_mean", s.spp_mean},
            {"spp_max", s.spp_max},
            {"batch_size", s.batch_size},
            {"max_bounces", s.max_bounces},
            {"seed", s.seed},
            {"threads", s.threads},
            {"emissive_triangles", s.emissive_triangles},
            {"surface_texels", s.surface_texels},
            {"buried_texels", s.buried_texels},
            {"valid_texels", s.valid_texels},
            {"paths", s.paths},
            {"rays", s.rays},
            {"non_finite_samples", s.non_finite_samples},
            {"seconds", s.seconds},
            {"mean_luminance", s.mean_luminance},
            {"mean_std_error", s.mean_std_error},
            {"mean_relative_std_error", s.mean_relative_std_error},
            {"rms_std_error_over_mean", s.rms_std_error_over_mean},
            {"texels_above_target", s.texels_above_target},
            {"above_target_share", s.above_target_share}};
}

ReferenceStats reference_stats_from_json(const nlohmann::json& j) {
    ReferenceStats s;
    s.lightmap = j.at("lightmap");
    s.spp = j.at("spp");
    s.max_spp = j.at("max_spp");
    s.target_rel_se = j.at("target_rel_se");
    s.spp_min = j.at("spp_min");
    s.spp_mean = j.at("spp_mean");
    s.spp_max = j.at("spp_max");
    s.batch_size = j.at("batch_size");
    s.max_bounces = j.at("max_bounces");
    s.seed = j.at("seed");
    s.threads = j.at("threads");
    s.emissive_triangles = j.at("emissive_triangles");
    s.surface_texels = j.at("surface_texels");
    s.buried_texels = j.at("buried_texels");
    s.valid_texels = j.at("valid_texels");
    s.paths = j.at("paths");
    s.rays = j.at("rays");
    s.non_finite_samples = j.at("non_finite_samples");
    s.seconds = j.at("seconds");
    s.mean_luminance = j.at("mean_luminance");
    s.mean_std_error = j.at("mean_std_error");
    s.mean_relative_std_error = j.at("mean_relative_std_error");
    s.rms_std_error_over_mean = j.at("rms_std_error_over_mean");
    // Absent from entries written before they were counted.
    s.texels_above_target = j.value("texels_above_target", std::size_t(0));
    s.above_target_share = j.value("above_target_share", 0.0);
    return s;
}

std::optional<ReferenceResult> ReferenceCache::load(const std::string& key) const {
    if (!std::filesystem::exists(stats_path(key))) return std::nullopt;
    try {
        ReferenceResult r;
        nlohmann::json j;
        std::ifstream(stats_path(key)) >> j;
        r.stats = reference_stats_from_json(j.at("stats"));
        r.lightmap = read_exr(image_path(key));
        if (r.lightmap.width != r.stats.lightmap || r.lightmap.height != r.stats.lightmap)
            throw std::runtime_error("the image is not the size the stats give");
        r.classes = read_class_map(classes_path(key), r.lightmap.width);
        r.valid = reference_mask(r.lightmap);
        return r;
    } catch (const std::exception& e) {
        log_warn("reference cache: ", stats_path(key).string(), " unreadable (", e.what(), "); tracing again");
        return std::nullopt;
    }
}

void ReferenceCache::store(const std::string& key, const ReferenceResult& r) const {
    std::filesystem::create_directories(dir_);
    write_atomically(image_path(key), [&](const std::filesystem::path& p) { write_image(p, r.lightmap); });
    write_atomically(classes_path(key),
                     [&](const std::filesystem::path& p) { write_class_map(p, r.classes, r.lightmap.width); });
    const nlohmann::json j = {{"key", key}, {"tracer_version", kReferenceTracerVersion}, {"stats", reference_stats_json(r.stats)}};
    write_atomically(stats_path(key), [&](const std::filesystem::path& p) {
        std::ofstream f(p);
        f << j.dump(2) << '\n';
        if (!f) throw std::runtime_error(cat(p.string(), ": cannot write"));
    });
}

ReferenceResult acquire_reference(const Scene& atlased, const ReferenceOptions& options,
                                  const std::optional<std::filesystem::path>& cache_dir) {
    const std::string what = cat(options.lightmap, "x", options.lightmap, ", ", options.spp, " spp",
                                 options.target_rel_se > 0.0 ? cat(" up to ", std::max(options.max_spp, options.spp),
                                                                   " for relative SE ", options.target_rel_se)
                                                             : std::string(),
                                 ", up to ", options.max_bounces, " bounces");
    if (!cache_dir) {
        log_info("tracing reference ", what, " (not cached)");
        return trace_reference(atlased, options);
    }
    const ReferenceCache cache(*cache_dir);
    const std::string key = reference_cache_key(atlased, options);
    if (auto hit = cache.load(key)) {
        log_info("reference: cache hit ", cache.image_path(key).string());
        if (!class_map_has_enclosure(hit->classes)) {
            // An entry from before the enclosure classes: derive them again (rays only, no paths).
            hit->classes = reference_surface_classes(atlased, options.lightmap);
            try {
                write_atomically(cache.classes_path(key), [&](const std::filesystem::path& p) {
                    write_class_map(p, hit->classes, options.lightmap);
                });
            } catch (const std::exception& e) {
                log_warn("reference cache: cannot update ", cache.classes_path(key).string(), ": ", e.what());
            }
        }
        return std::move(*hit);
    }
    log_info("tracing reference ", what, " (cached to ", cache.image_path(key).string(), ")");
    ReferenceResult r = trace_reference(atlased, options);
    try {
        cache.store(key, r);
    } catch (const std::exception& e) {
        log_warn("reference cache: cannot store ", cache.image_path(key).string(), ": ", e.what());
    }
    return r;
}

}  // namespace lc
