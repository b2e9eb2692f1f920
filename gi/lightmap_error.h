// Error of a lightmap against a reference (gi/reference_tracer), for the
// speed-against-error benchmarks. Compares the diffuse part only: the
// luminance of RGB (indirect irradiance / pi), over the texels of a mask.
#pragma once

#include "engine/image_io.h"

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace lc {

struct LightmapErrorOptions {
    // Relative errors divide by max(reference luminance, floor), with
    // floor = floor_fraction * mean reference luminance over the mask, so
    // texels in near darkness do not dominate. If the reference is zero on the
    // whole mask, mean_relative is 0 for a zero test image and Inf otherwise.
    double floor_fraction = 0.01;
    // >= 0: use this floor instead (the per-class errors use the whole mask's).
    double absolute_floor = -1.0;
};

// Per-texel surface classes, as bits of one byte (0 = no surface):
// orientation from the texel's normal (up: normal.y > 0.7, down: < -0.7,
// vertical: the rest), exposure (exterior: most of the texel's hemisphere
// sees out of the scene; interior: the rest) and enclosure (enclosed: most of
// the hemisphere meets a surface within one voxel of the default grid, the
// distance the cone tracer's cones skip, so it cannot see such an enclosure,
// e.g. the inside of a part modelled inside out; not enclosed: the rest).
// gi/reference_tracer computes them.
enum SurfaceClass : std::uint8_t {
    kSurfaceUp = 1,
    kSurfaceDown = 2,
    kSurfaceVertical = 4,
    kSurfaceInterior = 8,
    kSurfaceExterior = 16,
    kSurfaceEnclosed = 32,
    kSurfaceNotEnclosed = 64,
};
struct SurfaceClassName {
    SurfaceClass bit;
    const char* name;
};
inline constexpr std::array<SurfaceClassName, 7> kSurfaceClasses{{{kSurfaceUp, "up"},
                                                                  {kSurfaceDown, "down"},
                                                                  {kSurfaceVertical, "vertical"},
                                                                  {kSurfaceInterior, "interior"},
                                                                  {kSurfaceExterior, "exterior"},
                                                                  {kSurfaceEnclosed, "enclosed"},
                                                                  {kSurfaceNotEnclosed, "not_enclosed"}}};
// Class maps written before the enclosure bits existed have neither on any
// texel: such a map should be derived again from the scene.
bool class_map_has_enclosure(const std::vector<std::uint8_t>& classes);

struct LightmapError {
    std::size_t compared = 0;        // masked texels where both values are finite
    std::size_t non_finite = 0;      // masked texels skipped: a NaN/Inf in either image
    double rmse = 0.0;               // sqrt(mean (Y_test - Y_ref)^2)
    double mean_relative = 0.0;      // mean |Y_test - Y_ref| / max(Y_ref, floor)
    double max_abs = 0.0;            // max |Y_test - Y_ref|
    double bias = 0.0;               // mean (Y_test - Y_ref)
    double mean_reference = 0.0;     // mean Y_ref
    double mean_test = 0.0;          // mean Y_test
    double relative_rmse = 0.0;      // rmse / mean_reference (0 when that is 0)
    double floor = 0.0;              // the floor used
    // The reference's own noise taken out: E[(Y_test - Y_ref)^2] = true
    // squared error + SE^2 for a noise-free test image, so
    // sqrt(max(0, mean (Y_test - Y_ref)^2 - mean SE^2)), SE from the
    // reference's A (negative A counts as 0).
    double reference_noise_rms = 0.0;           // sqrt(mean SE^2)
    double rmse_noise_corrected = 0.0;
    double relative_rmse_noise_corrected = 0.0; // / mean_reference (0 when that is 0)
    double mean_ratio = 0.0;                    // mean_test / mean_reference (0 when that is 0)
};

struct ClassError {
    const char* name;   // kSurfaceClasses' names
    LightmapError error;
};

// Luminance weights of shaders/gi/cone_trace.glsl (Rec. 709).
double lightmap_luminance(const float* rgba);

// `test` and `reference` must have the same size and `mask` one byte per
// texel (non-zero = compare); throws std::invalid_argument naming what
// differs otherwise.
LightmapError lightmap_error(const FloatImage& test, const FloatImage& reference, const std::vector<std::uint8_t>& mask,
                             const LightmapErrorOptions& options = {});

// Where the error lies, as a lightmap that shows it on the scene (`render
// --gi lightmap --lightmap-in MAP.exr --aov irradiance`): per texel the signed
// relative error of the luminance, d = (test - reference) / max(reference,
// floor), as R = max(d, 0) (too bright) and B = max(-d, 0) (too dark); G and
// A (no specular part) are 0, and so is every texel outside the mask or with
// a value that is not finite. `floor`: LightmapError::floor of the same images.
FloatImage lightmap_error_map(const FloatImage& test, const FloatImage& reference, const std::vector<std::uint8_t>& mask,
                              double floor);

// The same metrics per surface class (kSurfaceClasses order), each over the
// mask's texels of that class, relative errors with the whole mask's floor.
// `classes` has one byte of SurfaceClass bits per texel.
std::vector<ClassError> lightmap_error_by_class(const FloatImage& test, const FloatImage& reference,
                                                const std::vector<std::uint8_t>& mask,
                                                const std::vector<std::uint8_t>& classes,
                                                const LightmapErrorOptions& options = {});

// The numbers as JSON (the keys bench error and bench sweep write), and
// {class name: numbers} for the per-class errors.
// Directional specular's gradient u (gi/cone_trace.glsl, xyz of a direction
// texture) against a reference u, e.g. a bake refined until converged
// (docs/refinement.md), over `texels` (lightmap position and unit normal,
// as reference_texels gives them) where the mask is set and both are
// finite: the RMS of the difference along and across the normal, and what
// it does to the client's specular: the model's cap mean
// (common/indirect.glsl lc_specular_directional) for 32 cosine-distributed
// reflection directions per texel, caps of tan(half angle) `tan_half`,
// anchored at the luminance of `anchor`'s RGB, as a relative RMS against the
// same with the reference u, and that of u = 0 (no gradient).
struct DirectionTexel {
    int x = 0, y = 0;
    glm::vec3 normal{0.0f, 0.0f, 1.0f};
};
struct DirectionError {
    std::size_t compared = 0;
    double along_rms = 0.0, along_bias = 0.0, across_rms = 0.0;   // of u_test - u_reference
    double mean_test_length = 0.0, mean_reference_length = 0.0;   // mean |u|
    double specular_relative_rmse = 0.0;       // client specular, u_test against u_reference
    double no_gradient_relative_rmse = 0.0;    // the same for u = 0
    float tan_half = 0.25f;
};
DirectionError direction_error(const FloatImage& test, const FloatImage& reference, const FloatImage& anchor,
                               const std::vector<std::uint8_t>& mask, const std::vector<DirectionTexel>& texels,
                               float tan_half = 0.25f);
nlohmann::json direction_error_json(const DirectionError& e);

nlohmann::json lightmap_error_json(const LightmapError& e);
nlohmann::json class_errors_json(const std::vector<ClassError>& errors);

}  // namespace lc
