// Ground truth for the lightmap: a CPU Monte Carlo path tracer (Embree 3 for
// the ray queries, no GL) that computes, for every lightmap texel, the same
// quantity the cone tracer stores in RGB: the diffuse *indirect* irradiance /
// pi at the texel's surface point, albedo-free (see docs/reference.md).
//
// "Indirect" means what the voxel cone tracer gathers: light arriving from
// other surfaces, i.e. their emission plus everything they reflect (lit by
// the punctual lights or by other surfaces, any number of bounces). The
// punctual lights' own direct light at the texel is the client's job and is
// left out, as in shaders/inject_light.comp + shaders/gi/cone_trace.glsl.
//
// Per texel: paths from the texel's surface point, cosine-weighted directions
// (stratified within each batch of paths), next-event estimation at the texel
// and at every hit: to the punctual lights (evaluated as
// shaders/common/punctual_light.glsl does) and to the emissive triangles
// (chosen by power, combined with the cosine-sampled hits by the power
// heuristic), Lambertian surfaces with the base colour (texture included)
// times (1 - metallic), Russian roulette from bounce 3 on. The standard error
// comes from the spread of independent batch means; with a target relative
// SE, texels take more batches until they reach it or the cap.
// Deterministic for a seed, whatever the thread count.
#pragma once

#include "engine/image_io.h"
#include "engine/scene.h"

#include <algorithm>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace lc {

// The command line's cap on paths per texel with a target (bake --reference
// and the benchmarks' references): texels lit only through rare paths need
// many (docs/reference.md).
inline constexpr int kDefaultReferenceMaxSpp = 65536;

struct ReferenceOptions {
    int lightmap = 1024;          // texels per edge: the resolution the scene's uv1 was atlased for
    int spp = 64;                 // paths per texel: the fixed count, or the minimum with a target
    int max_spp = 0;              // with a target: the cap per texel (0 = spp, i.e. no adaptive samples)
    // > 0: a texel takes more batches until SE / max(Y, floor) <= this, with
    // floor = 1 % of the mean luminance after the first `spp` paths per texel.
    double target_rel_se = 0.0;
    int max_bounces = 16;         // surface hits per path after the texel (1 = what a 1-bounce VCT bake holds)
    int roulette_from = 3;        // Russian roulette after this many bounces
    std::uint64_t seed = 1;
    int threads = 0;              // 0 = std::thread::hardware_concurrency()
    // Called from the calling thread with ("trace" or, adaptive, "converge", fraction done); may be empty.
    std::function<void(const std::string&, float)> progress;
};

// What texel (x, y) stands for: its surface point, as the GPU TSG finds it
// (shaders/tsg.frag): the texel centre on the triangle (kind 1), else the
// triangle's nearest point to the centre (kind 2, an edge texel).
struct ReferenceTexel {
    int x = 0, y = 0;
    int kind = 0;                 // 1 = centre on the triangle, 2 = edge texel
    int mesh = 0;
    std::uint32_t triangle = 0;
    glm::vec3 position{0.0f};
    glm::vec3 normal{0.0f, 0.0f, 1.0f};   // interpolated shading normal, unit
};

struct ReferenceStats {
    int lightmap = 0, spp = 0, max_spp = 0, max_bounces = 0, threads = 0;
    double target_rel_se = 0.0;
    std::uint64_t seed = 0;
    int batch_size = 0;               // paths per batch: a stratified set of first directions
    std::size_t emissive_triangles = 0;   // sampled by next-event estimation
    // Paths per valid texel (with a target they differ).
    int spp_min = 0, spp_max = 0;
    double spp_mean = 0.0;
    std::size_t surface_texels = 0;   // texels the TSG would mark valid (centre + edge)
    std::size_t buried_texels = 0;    // of those, left out: most first hits were back faces
    std::size_t valid_texels = 0;     // surface - buried: where the reference holds a value
    std::size_t paths = 0;
    std::size_t rays = 0;             // extension + shadow rays
    std::size_t non_finite_samples = 0;   // dropped (should stay 0)
    double seconds = 0.0;             // tracing wall time (BVH build included)
    // Noise: per valid texel, the standard error of its mean luminance.
    double mean_std_error = 0.0;      // mean over valid texels, luminance units
    // Mean over valid texels of std_error / max(luminance, 1 % of the mean
    // luminance): the floor keeps dark texels from dominating.
    double mean_relative_std_error = 0.0;
    // sqrt(mean SE^2) / mean luminance: the noise that enters an RMSE against it.
    double rms_std_error_over_mean = 0.0;
    // With a target: valid texels whose relative SE (as above) ended over it
    // (most stopped at the cap; a few near it moved with the floor, which the
    // pilot set), and their share of the mean relative SE. A large share
    // says: raise the cap.
    std::size_t texels_above_target = 0;
    double above_target_share = 0.0;
    double mean_luminance = 0.0;
};

struct ReferenceResult {
    // RGB = indirect irradiance / pi; A = standard error of the RGB's
    // luminance for valid texels (>= 0), -1 where the texel holds no value
    // (no surface, or buried). Rows in TEXCOORD_1 order like the VCT lightmap.
    FloatImage lightmap;
    std::vector<std::uint8_t> valid;  // width * height, 1 where the reference holds a value
    std::vector<std::uint8_t> classes;   // width * height, SurfaceClass bits (gi/lightmap_error.h), 0 = no surface
    ReferenceStats stats;
};

// The texel sample points of the scene's uv1 atlas at this resolution: every
// texel a triangle's area touches (conservative, like the TSG), claimed by
// the triangle containing its centre, else the nearest triangle. Triangles of
// zero world or uv1 area are skipped. Throws std::runtime_error when a mesh
// lacks uv1 or resolution is outside [1, 16384].
std::vector<ReferenceTexel> reference_texels(const Scene& scene, int resolution);

// Where a texel's paths start (its point moved off the surface and, for edge
// texels, towards its triangle's inside) and the scene-relative ray epsilon:
// shared with the GPU path tracer so both trace from the same points.
float reference_ray_epsilon(const Scene& scene);
glm::vec3 reference_path_origin(const Scene& scene, const ReferenceTexel& texel, float epsilon);

// Cov(w)^-1 m for cosine-distributed w around `normal`: 4 (I - n n^T) m + 18
// n n^T m, the linear fit's gradient from a mean moment m (directional
// specular; gi/gpu_path_tracer.h directional_gradient;
// shaders/gi/directional_fit.glsl is its GLSL twin).
glm::vec3 gradient_fit(glm::vec3 moment, glm::vec3 normal);

// Paths for single texels on demand, with the reference's estimator: the
// progressive refinement's engine on machines whose GL is a software
// rasterizer (there Embree is far faster than compute shaders). Texel i is
// reference_texels(scene, resolution)[i], the GPU path tracer's order too.
class TexelPathSampler {
public:
    struct Sums {
        glm::vec3 rgb{0.0f};
        float paths = 0.0f;           // finite paths
        float sum_y = 0.0f, sum_y2 = 0.0f;
        float back = 0.0f;            // first hits on back faces
        float dropped = 0.0f;         // non-finite paths
        // Sum of each path's luminance times (the direction it arrived from -
        // 2n/3), world space: the moment the directional gradient is fitted
        // from (directional_gradient in gi/gpu_path_tracer.h).
        glm::vec3 y_dir{0.0f};
        float y_dir_norm2 = 0.0f;     // sum over paths of |gradient_fit(the path's moment)|^2
    };
    TexelPathSampler(const Scene& scene, int resolution, int max_bounces = 16, int roulette_from = 3,
                     std::uint64_t seed = 1);
    // The same scene (shared, not rebuilt) with other punctual lights.
    TexelPathSampler(const TexelPathSampler& other, const std::vector<Light>& lights);
    ~TexelPathSampler();
    std::size_t texel_count() const;
    const ReferenceTexel& texel(std::size_t i) const;
    // `paths` more paths of texel i into `sums`; path k of a texel always uses
    // the same random stream. Safe from several threads for distinct `sums`.
    void add_paths(std::size_t i, int paths, Sums& sums) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// The specular cone's cap: the tangent of its half-angle for a roughness
// (GLSL twin: lc_specular_cap_tan in shaders/common/brdf.glsl).
inline float specular_cap_tan(float roughness) { return std::clamp(roughness * roughness, 0.05f, 1.0f); }

// The ground truth of the specular cone (shaders/gi/cone_trace.glsl
// lc_trace_specular; common/indirect.glsl lc_specular_directional evaluates
// the same cap from a directional lightmap): the mean luminance of the light
// arriving at a surface point from the directions of a cap around `axis`,
// uniform over its solid angle, counting what the lightmap's RGB counts
// (surfaces' emission and reflection; the punctual lights only through what
// they light). Directions below the surface are left out of the mean.
struct SpecularCap {
    glm::vec3 position{0.0f};              // on the surface
    glm::vec3 normal{0.0f};                // unit, the lit side; 0 = no surface (estimate 0)
    glm::vec3 axis{0.0f, 0.0f, 1.0f};      // unit: the reflected view direction
    float tan_half = 0.05f;                // tangent of the cap's half-angle
};
struct CapEstimate {
    float luminance = 0.0f;
    float std_error = 0.0f;   // of `luminance`, from the spread of stratified batch means
    int paths = 0;            // counted (directions above the surface)
};

// `options.spp` paths per cap (stratified in batches, at least two), with
// the reference's estimator from the first hit on; max_bounces,
// roulette_from, seed, threads and progress as for the lightmap. The same
// result for a seed whatever the thread count.
std::vector<CapEstimate> trace_specular_caps(const Scene& scene, const std::vector<SpecularCap>& caps,
                                             const ReferenceOptions& options);

// Traces the reference lightmap. The scene must be atlased (Mesh::uv1);
// throws std::runtime_error on bad options, a scene without uv1, or an
// Embree error.
ReferenceResult trace_reference(const Scene& scene, const ReferenceOptions& options);

// Per texel (width * height = resolution^2), the SurfaceClass bits of
// gi/lightmap_error.h for every surface texel, 0 elsewhere: up / down /
// vertical from the texel's normal, exterior when more than half of a fixed
// set of cosine-distributed rays from its point leave the scene, else
// interior. The scene must be atlased.
std::vector<std::uint8_t> reference_surface_classes(const Scene& scene, int resolution);

// Whether points lie inside closed geometry, by the tracer's "buried" rule:
// more than half of a fixed set of rays from the point first hit back faces.
// For placing benchmark cameras; builds the Embree scene once.
class InsideTest {
public:
    explicit InsideTest(const Scene& scene);
    ~InsideTest();
    bool inside(glm::vec3 p) const;

private:
    struct Rays;
    std::unique_ptr<Rays> rays_;
};

// The validity mask a reference EXR carries in A (A >= 0 where valid).
std::vector<std::uint8_t> reference_mask(const FloatImage& reference);

}  // namespace lc
