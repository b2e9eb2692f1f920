// VRLM marking (view-restricted lightmap marking): renders a depth map for
// the current camera and the two predicted ones (keeping the maps of earlier
// runs: a camera within a fraction of a depth-map pixel of a kept map's
// camera uses that map), then writes the Markmap:
// an R8UI texture over the lightmap, bit 0 = needs specular, bit 1 = needs
// diffuse, and appends the marked texels to the cone tracer's list. Which
// bits a visible texel gets is the scheduler's FramePlan. The pass visits
// the TSG's surface texels only (listed once per TSG, in 8x8 tiles), and of
// those only the tiles that may need a mark: tiles in the fill rows, and
// tiles that meet a camera's frustum (on the CPU) and are not wholly behind
// what its depth map holds (on the GPU, from the maps' farthest-depth
// pyramids, shaders/vrlm_tiles.comp). A marking that tests
// the cameras also writes which texels they see (in_view()), which the server
// uses to send what is out of view only once the lightmap settles.
#pragma once

#include "engine/depth_pass.h"
#include "engine/gl_objects.h"
#include "engine/gpu_scene.h"
#include "engine/shader.h"
#include "engine/stage_timer.h"
#include "gi/depth_pyramid.h"
#include "gi/dead_reckoning.h"
#include "gi/texel_gbuffer.h"
#include "gi/update_scheduler.h"

#include <vector>

namespace lc {

constexpr std::uint8_t kMarkSpecular = 1, kMarkDiffuse = 2;
// Cameras one marking pass takes: the union over clients of their current
// and predicted poses (the server fills it, current poses first).
constexpr std::size_t kMaxMarkCameras = 8;

struct MarkerOptions {
    int depth_width = 320;       // depth map size per camera (aspect follows the camera)
    float depth_bias = 0.0f;     // world units added to the threshold; 0 = 0.2 % of the scene radius
    float depth_pixels = 3.0f;   // threshold slope in depth-map pixels of surface at the texel's distance
    // A kept depth map serves a camera turned from its own by at most this many
    // depth-map pixels and moved by at most a quarter of the depth bias (a
    // smoothly moving camera's current pose is its last predicted one); 0 =
    // draw every camera's map in every run.
    float reuse_pixels = 0.25f;
    // Visit only the tiles of surface texels that may get a mark (in the
    // fill rows, or in a camera's frustum and not behind its depth map);
    // false = every surface texel, as before (the marks are the same either way).
    bool cull_tiles = true;
};

class VrlmMarker {
public:
    VrlmMarker(int lightmap_resolution, const MarkerOptions& options = {});

    // Marks for `plan` and appends the marked texels to `texel_list` (the
    // cone tracer's, emptied first: ConeTracer::clear_list). `cameras` (1 to
    // kMaxMarkCameras poses; more are ignored) are used when plan.mark_visible.
    void run(const GpuScene& scene, const TexelGBuffer& tsg, const FramePlan& plan,
             const std::vector<CameraPose>& cameras, GLuint stale, GLuint texel_list, StageTimer* timer = nullptr);

    GLuint markmap() const { return markmap_.id(); }   // R8UI
    // R8UI, 1 = in view of one of the cameras of the last run that tested
    // them (plan.mark_visible); kept through runs that do not.
    GLuint in_view() const { return in_view_.id(); }
    std::vector<std::uint8_t> read_in_view() const;
    std::vector<std::uint8_t> read_markmap() const;
    // Nothing marked (a frame with nothing to compute skips run()).
    void clear();

    std::size_t valid_texels() const { return valid_count_; }   // the TSG's surface texels
    // The last run's cameras: how many depth maps it drew, and how many
    // cameras a map kept from earlier (or drawn for another camera of the
    // same run) served.
    std::size_t depth_maps_drawn() const { return drawn_; }
    std::size_t depth_maps_reused() const { return reused_; }
    // The surface texels the last run visited (all of them without
    // cull_tiles or for a full trace). Reads a counter back from the GPU.
    std::size_t texels_visited() const;

private:
    // A depth map kept in a layer of depth_maps_.
    struct DepthLayer {
        const GpuScene* scene = nullptr;   // nullptr: empty
        std::uint64_t generation = 0;      // the TSG run whose geometry it shows
        Camera camera;
        float aspect = 1.0f;
        glm::mat4 view_proj{1.0f};
        std::uint64_t last_used = 0;       // the run that last used it
    };
    static constexpr std::size_t kDepthLayers = 2 * kMaxMarkCameras;   // this run's and the last run's
    // An 8x8 tile's surface texels: a slice of the valid-texel list, and the
    // box bounding their surface points.
    struct TexelTile {
        GLuint first = 0, count = 0;   // entries of valid_ (after its count)
        int row = 0;                   // the tile's first lightmap row
        glm::vec3 lo{0.0f}, hi{0.0f};  // bounds of its surface points
    };
    static constexpr GLuint kVisitAlways = 256;       // vrlm_tiles.comp LC_VISIT_ALWAYS
    static constexpr GLuint kTestEveryCamera = 512;   // LC_TEST_EVERY_CAMERA
    static constexpr std::size_t kVisitHeader = 8 * sizeof(GLuint);   // dispatch x, y, z, tiles, texels, padding

    void render_depth_maps(const GpuScene& scene, const std::vector<CameraPose>& cameras, std::uint64_t generation);
    bool serves(const DepthLayer& layer, const Camera& camera, float aspect, float radius) const;
    float depth_bias(float scene_radius) const {
        return options_.depth_bias > 0.0f ? options_.depth_bias : 0.002f * scene_radius;
    }
    void list_valid_texels(const TexelGBuffer& tsg);
    // The tiles the tile pass considers: (first entry of valid_, texel
    // count, flags, tile index); flags = the cameras whose frustum the tile
    // meets (bits 0-7), kVisitAlways, kTestEveryCamera (no tile test).
    std::vector<glm::uvec4> candidate_tiles(const FramePlan& plan, bool use_cameras) const;
    void set_camera_uniforms(const Program& program, const Scene& scene, float yfov) const;
    void clear_in_view();

    int resolution_;
    MarkerOptions options_;
    DepthPass depth_pass_;
    Program mark_program_, tiles_program_;
    DepthPyramid pyramid_;
    Framebuffer fbo_;
    Texture depth_maps_, markmap_, in_view_;
    Buffer valid_;                     // count, then the surface texels (x | y << 16, in 8x8 tiles)
    std::vector<TexelTile> tiles_;     // the non-empty tiles of valid_, in its order
    Buffer boxes_;                     // per tile: its surface points' bounds (two vec4)
    Buffer candidates_;                // this run's candidate_tiles()
    Buffer visit_;                     // the tiles the texel pass visits (vrlm_tiles.comp's header and list)
    std::size_t valid_count_ = 0;
    std::uint64_t valid_generation_ = 0;   // the TSG run it lists (0: none yet)
    int depth_height_ = 0;
    std::vector<DepthLayer> layers_;
    std::uint64_t runs_ = 0;
    std::size_t drawn_ = 0, reused_ = 0;
    // The distinct maps this run tests: matrix, clip planes and layer.
    std::vector<glm::mat4> view_proj_;
    std::vector<glm::vec2> near_far_;
    std::vector<GLint> layer_;
};

// The camera of a pose, with near/far fitted to the scene.
Camera camera_of_pose(const CameraPose& pose, const Scene& scene);

}  // namespace lc
