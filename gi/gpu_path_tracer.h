// The GPU texture-space path tracer (GL 4.5 compute): the scene's triangles
// in a SAH BVH (gi/bvh.h) in storage buffers, base colour textures in one
// sRGB texture array, emissive triangles as lights, and per lightmap texel
// running sums of its path samples. The texels and their path origins are
// the reference tracer's (gi/reference_tracer.h: the TSG's rules on the CPU),
// and the estimator is the same (shaders/path_trace_texels.comp), so the
// Embree tracer is the independent check of this one.
#pragma once

#include "engine/gl_objects.h"
#include "engine/light_set.h"
#include "engine/scene.h"
#include "engine/shader.h"
#include "engine/stage_timer.h"

#include <cstdint>
#include <vector>

namespace lc {

struct PathTracerOptions {
    int max_bounces = 16;      // surface hits per path after the texel (the reference's default)
    int roulette_from = 3;     // Russian roulette after this many bounces
    int texture_size = 512;    // base colour layers are resampled to this size (at most)
    std::uint32_t seed = 1;
};

// One texel's samples: the running sums the GPU keeps.
struct TexelEstimate {
    glm::vec3 sum{0.0f};
    float paths = 0.0f;        // finite paths
    float sum_y = 0.0f, sum_y2 = 0.0f;   // luminance and its square
    float back = 0.0f;         // first hits on back faces
    float dropped = 0.0f;      // non-finite paths
    glm::vec3 y_dir{0.0f};     // sum of luminance x (arrival direction - 2n/3) (TexelPathSampler::Sums::y_dir)
    float y_dir_norm2 = 0.0f;  // TexelPathSampler::Sums::y_dir_norm2
    // Per-path variance of the fitted gradient (sum over components), over the mean luminance squared:
    // what one path's u would scatter by (0 below two paths).
    float gradient_variance(glm::vec3 normal) const;
    glm::vec3 mean() const { return paths > 0.0f ? sum / paths : glm::vec3(0.0f); }
    float luminance() const { return paths > 0.0f ? sum_y / paths : 0.0f; }
    // Standard error of the mean luminance (0 below two paths).
    float std_error() const;
    // Most first hits on back faces: inside or behind geometry (the reference's rule).
    bool buried() const { return 2.0f * back > paths + dropped; }
};

// Directional specular's gradient u (gi/cone_trace.glsl: Y(w) ~ Y (1 + u.(w -
// 2n/3))) from a texel's path sums: the least-squares linear fit of the
// incident luminance under the cosine weighting the paths sample with. Its
// constant is the mean luminance (the mean of w is 2n/3) and its gradient
// Cov(w)^-1 E[Y (w - 2n/3)], Cov = diag(1/4, 1/4, 1/18) in the tangent frame;
// u is the gradient over the constant, each component clamped to `range` (the
// stream's). 0 without light. (gradient_fit in gi/reference_tracer.h is the Cov^-1 part.)
glm::vec3 directional_gradient(glm::vec3 y_dir_sum, float sum_y, glm::vec3 normal, float range = 4.0f);

class GpuPathTracer {
public:
    // `scene` must be atlased for `resolution`; throws std::runtime_error
    // otherwise (reference_texels' errors).
    GpuPathTracer(const Scene& scene, int resolution, const PathTracerOptions& options = {});

    int resolution() const { return resolution_; }
    std::size_t texel_count() const { return texels_.size(); }
    // Lightmap texel (x, y) of texel index i.
    glm::ivec2 texel(std::size_t i) const { return texels_[i]; }
    glm::vec3 normal(std::size_t i) const { return normals_[i]; }   // its unit normal (the paths' hemisphere)
    std::size_t triangles() const { return triangles_; }
    int bvh_depth() const { return bvh_depth_; }

    // Clears every texel's sums (a light change).
    void reset();
    // `paths` more paths for work[offset, offset + count) (texel indices in
    // the storage buffer `work`), lit by `lights` (its block is bound).
    void trace(const LightSet& lights, GLuint work, std::uint32_t offset, std::uint32_t count, int paths,
               StageTimer* timer = nullptr);
    // `paths` more paths for every texel (a work list of all of them).
    void trace_all(const LightSet& lights, int paths, StageTimer* timer = nullptr);

    std::vector<TexelEstimate> read_estimates() const;   // one per texel index (reads back)
    // Replaces every texel's sums (4 floats each, the buffers' layout): the CPU engine's results.
    void upload_sums(const std::vector<float>& sums, const std::vector<float>& moments,
                     const std::vector<float>& directions);
    GLuint sums() const { return sum_.id(); }            // vec4 per texel: RGB sum, paths
    GLuint moments() const { return moments_.id(); }     // vec4: sum Y, sum Y^2, back, dropped
    GLuint directions() const { return directions_.id(); }   // vec4: the directional moment y_dir, y_dir_norm2
    GLuint texel_map() const { return texel_map_.id(); } // R32I lightmap-sized: texel index, -1 = none
    GLuint texel_data() const { return texel_data_.id(); }   // 2 vec4 per texel: origin + packed (x, y), normal
    std::uint64_t paths_dispatched() const { return paths_traced_; }
    // Paths ended early because llvmpipe's loop limit was near (their tail is
    // lost; see shaders/gi/bvh_trace.glsl), since construction (reads back).
    std::uint64_t truncated_paths() const;

private:
    int resolution_;
    PathTracerOptions options_;
    Program program_;
    Buffer nodes_, tri_geom_, tri_shade_, materials_, emitters_, texel_data_, sum_, moments_, directions_, all_work_, truncated_;
    Texture layers_, texel_map_;
    std::vector<glm::ivec2> texels_;
    std::vector<glm::vec3> normals_;
    std::size_t triangles_ = 0;
    int bvh_depth_ = 0;
    float epsilon_ = 0.0f;
    std::uint64_t paths_traced_ = 0;
};

}  // namespace lc
