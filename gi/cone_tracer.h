// Cone tracing into the lightmap over a list of texels (compacted on the GPU
// and dispatched indirectly, so cost follows the texel count): diffuse cones
// give RGB = irradiance / pi, one specular cone gives A.
#pragma once

#include "engine/gl_objects.h"
#include "engine/shader.h"
#include "engine/stage_timer.h"
#include "gi/area_light_set.h"
#include "gi/light_injection.h"
#include "gi/texel_gbuffer.h"
#include "gi/voxel_grid.h"

#include <string>
#include <vector>

namespace lc {

struct ConeOptions {
    int diffuse_cones = 6;        // cones over the hemisphere (1..32)
    float aperture_deg = 0.0f;    // full diffuse cone aperture; 0 = derived so the cones tile the hemisphere
    float step = 0.5f;            // march step as a fraction of the cone diameter
    float normal_offset = 1.0f;   // start offset along the normal, in voxels
    // Step over samples that read only empty cells after one fetch of the
    // occupancy volume (Voxelizer::occupancy()): the same result, cheaper.
    bool skip_empty = true;
};

// Directions (tangent space, z = normal) and solid-angle weights of the
// diffuse cones: a spherical Fibonacci set, equal solid angle per cone.
std::vector<glm::vec4> diffuse_cone_set(int count);
float diffuse_cone_tan(const ConeOptions& options);

// Sets the uniforms of shaders/gi/cone_trace.glsl on `program` and binds the
// radiance volumes to their units (4, 14..16, 19, 22, 23). Used by the lightmap pass and
// screen-vct.
void set_cone_uniforms(const Program& program, const VoxelGrid& grid, const ConeOptions& options,
                       const RadianceVolume& radiance);

// Directional specular's least-squares fit of the cones' luminance (the
// u_l1_fit uniform of shaders/gi/cone_trace.glsl): the inverse of their
// normalised solid-angle scatter around their mean direction, tangent space.
glm::mat3 directional_fit_matrix(const std::vector<glm::vec4>& cones);

enum ConeParts : int { kDiffuse = 1, kSpecular = 2 };

// What the lightmap's A holds (docs/gi.md): View = the specular luminance
// for one eye (the paper; the server traces it per client); Directional =
// view-independent: a gradient texture of the incident luminance relative to
// RGB's luminance (which A repeats), computed with the diffuse part,
// evaluated by every client for its own eye.
enum class SpecularMode { View, Directional };
const char* to_string(SpecularMode mode);
SpecularMode parse_specular_mode(const std::string& text);   // "view" | "directional"; throws std::invalid_argument

class ConeTracer {
public:
    ConeTracer(int resolution, const VoxelGrid& grid);

    // Empties the texel list (texel_list()); the marker (gi/vrlm_marker.h)
    // appends the texels it marks.
    void clear_list();

    struct Counts {
        std::size_t texels = 0, diffuse = 0, specular = 0;
    };
    Counts listed() const;   // reads back the list header

    // Computes `parts` of the listed texels that need them into `lightmap`
    // (RGBA16F); clears `stale` (R8UI) where diffuse was computed. The
    // diffuse part adds the analytic light of `area_lights`. With a
    // `direction` texture (RGBA16F) the diffuse part also writes the
    // directional specular: A and the gradient into `direction`.
    void run(const TexelGBuffer& tsg, const RadianceVolume& radiance, const AreaLightSet& area_lights, GLuint lightmap,
             GLuint stale, int parts,
             const glm::vec3& camera_position, const ConeOptions& options, StageTimer* timer = nullptr,
             const char* stage = "diffuse", GLuint direction = 0);

    GLuint texel_list() const { return list_.id(); }
    GLuint buried() const { return buried_.id(); }   // R8: 1 where every cone starts inside geometry

private:
    VoxelGrid grid_;
    Program trace_program_;
    Buffer list_;
    Texture buried_;
};

}  // namespace lc
