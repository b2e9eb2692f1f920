#include "gi/vrlm_marker.h"

#include "engine/camera.h"
#include "engine/gl_state.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace lc {

Camera camera_of_pose(const CameraPose& pose, const Scene& scene) {
    Camera c;
    c.position = pose.position;
    c.forward = glm::normalize(pose.forward());
    c.up = glm::normalize(pose.up());
    c.yfov = pose.yfov;
    c.znear = 0.0f;
    c.zfar = 0.0f;
    CameraChoice keep;
    // choose_camera fits the clip planes; feed it the pose as a look-at.
    keep.look_at = std::make_pair(c.position, c.position + c.forward);
    keep.yfov_degrees = glm::degrees(pose.yfov);
    Camera fitted = choose_camera(scene, keep);
    fitted.up = c.up;   // keep the roll of the pose
    return fitted;
}

VrlmMarker::VrlmMarker(int lightmap_resolution, const MarkerOptions& options)
    : resolution_(lightmap_resolution),
      options_(options),
      mark_program_({{GL_COMPUTE_SHADER, "vrlm_mark.comp"}}),
      tiles_program_({{GL_COMPUTE_SHADER, "vrlm_tiles.comp"}}),
      fbo_(Framebuffer::create()),
      markmap_(Texture::create(GL_TEXTURE_2D)),
      in_view_(Texture::create(GL_TEXTURE_2D)),
      valid_(Buffer::create()) {
    glTextureStorage2D(markmap_.id(), 1, GL_R8UI, resolution_, resolution_);
    glTextureStorage2D(in_view_.id(), 1, GL_R8UI, resolution_, resolution_);
    clear();
    clear_in_view();
    glNamedBufferStorage(valid_.id(), (1 + static_cast<GLsizeiptr>(resolution_) * resolution_) * sizeof(GLuint), nullptr,
                         GL_DYNAMIC_STORAGE_BIT);
}

void VrlmMarker::list_valid_texels(const TexelGBuffer& tsg) {
    // Once per TSG, on the CPU, in 8x8 tiles: neighbouring entries are
    // neighbouring texels, so the tracer's SIMD groups, which take the marked
    // texels in this order, trace nearby cones (an atomic append on the GPU
    // would interleave distant tiles). Each tile's slice of the list and the
    // bounds of its surface points let a run visit only the tiles that may
    // need a mark.
    const int n = resolution_;
    const std::vector<float> position = tsg.read_position();
    std::vector<GLuint> list(1, 0);
    tiles_.clear();
    for (int ty = 0; ty < n; ty += 8)
        for (int tx = 0; tx < n; tx += 8) {
            TexelTile tile;
            tile.lo = glm::vec3(std::numeric_limits<float>::max());
            tile.hi = -tile.lo;
            tile.first = static_cast<GLuint>(list.size() - 1);
            tile.row = ty;
            for (int y = ty; y < std::min(n, ty + 8); ++y)
                for (int x = tx; x < std::min(n, tx + 8); ++x) {
                    const float* p = &position[(static_cast<std::size_t>(y) * n + x) * 4];
                    if (!(p[3] > 0.0f)) continue;
                    list.push_back(static_cast<GLuint>(x) | (static_cast<GLuint>(y) << 16));
                    tile.lo = glm::min(tile.lo, glm::vec3(p[0], p[1], p[2]));
                    tile.hi = glm::max(tile.hi, glm::vec3(p[0], p[1], p[2]));
                }
            tile.count = static_cast<GLuint>(list.size() - 1) - tile.first;
            if (tile.count > 0) tiles_.push_back(tile);
        }
    list[0] = static_cast<GLuint>(list.size() - 1);
    glNamedBufferSubData(valid_.id(), 0, static_cast<GLsizeiptr>(list.size() * sizeof(GLuint)), list.data());
    std::vector<glm::vec4> boxes;
    boxes.reserve(2 * tiles_.size());
    for (const TexelTile& t : tiles_) {
        boxes.emplace_back(t.lo, 0.0f);
        boxes.emplace_back(t.hi, 0.0f);
    }
    const std::size_t tiles = std::max<std::size_t>(tiles_.size(), 1);
    boxes_ = Buffer::create();
    glNamedBufferStorage(boxes_.id(), static_cast<GLsizeiptr>(tiles * 2 * sizeof(glm::vec4)),
                         boxes.empty() ? nullptr : boxes.data(), GL_DYNAMIC_STORAGE_BIT);
    candidates_ = Buffer::create();
    glNamedBufferStorage(candidates_.id(), static_cast<GLsizeiptr>(tiles * sizeof(glm::uvec4)), nullptr,
                         GL_DYNAMIC_STORAGE_BIT);
    visit_ = Buffer::create();
    glNamedBufferStorage(visit_.id(), static_cast<GLsizeiptr>(kVisitHeader + tiles * sizeof(glm::uvec2)), nullptr,
                         GL_DYNAMIC_STORAGE_BIT);
    valid_count_ = list.size() - 1;
    valid_generation_ = tsg.generation();
    clear();   // texels that lost their surface keep no mark
    clear_in_view();
}

std::vector<glm::uvec4> VrlmMarker::candidate_tiles(const FramePlan& plan, bool use_cameras) const {
    std::vector<glm::uvec4> out;
    out.reserve(tiles_.size());
    // Each camera's six clip planes (a x + b y + c z + d >= 0 inside), from
    // the rows of the matrix its texels are tested against.
    std::vector<glm::vec4> planes;
    if (use_cameras)
        for (const glm::mat4& m : view_proj_) {
            const glm::mat4 t = glm::transpose(m);
            for (int axis = 0; axis < 3; ++axis) {
                planes.push_back(t[3] + t[axis]);
                planes.push_back(t[3] - t[axis]);
            }
        }
    const std::size_t cameras = planes.size() / 6;
    const GLuint every_camera = (1u << cameras) - 1u;
    for (std::size_t i = 0; i < tiles_.size(); ++i) {
        const TexelTile& tile = tiles_[i];
        if (!options_.cull_tiles) {   // every tile, each texel tested against every camera
            out.emplace_back(tile.first, tile.count, kVisitAlways | kTestEveryCamera | every_camera, static_cast<GLuint>(i));
            continue;
        }
        GLuint flags = 0;
        if (plan.trace_all || (tile.row < plan.fill_row_end && tile.row + 8 > plan.fill_row_begin)) flags = kVisitAlways;
        // The box's bounding sphere, with a margin for the shader's rounding
        // at a plane (its test divides by w).
        const glm::vec3 center = 0.5f * (tile.lo + tile.hi);
        const float margin = 0.5f * glm::length(tile.hi - tile.lo) * 1.001f + 1e-4f * (glm::length(center) + 1.0f);
        for (std::size_t c = 0; c < cameras; ++c) {
            bool outside = false;
            for (int p = 0; p < 6 && !outside; ++p) {
                const glm::vec4& q = planes[c * 6 + p];
                outside = glm::dot(glm::vec3(q), center) + q.w < -margin * glm::length(glm::vec3(q));
            }
            if (!outside) flags |= 1u << c;
        }
        if (flags != 0) out.emplace_back(tile.first, tile.count, flags, static_cast<GLuint>(i));
    }
    return out;
}

bool VrlmMarker::serves(const DepthLayer& layer, const Camera& camera, float aspect, float radius) const {
    if (options_.reuse_pixels <= 0.0f) return false;
    const auto near = [](float a, float b) { return std::abs(a - b) <= 1e-5f * std::max(std::abs(a), std::abs(b)); };
    if (!near(layer.aspect, aspect) || !near(layer.camera.yfov, camera.yfov)) return false;
    // One depth-map pixel subtends 2 tan(fov/2) / height radians.
    const float turn = options_.reuse_pixels * 2.0f * std::tan(camera.yfov * 0.5f) / static_cast<float>(depth_height_);
    const float bias = depth_bias(radius);
    const auto angle = [](const glm::vec3& a, const glm::vec3& b) {
        return std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0f, 1.0f));
    };
    return glm::length(layer.camera.position - camera.position) <= 0.25f * bias &&
           angle(layer.camera.forward, camera.forward) <= turn && angle(layer.camera.up, camera.up) <= turn;
}

void VrlmMarker::render_depth_maps(const GpuScene& scene, const std::vector<CameraPose>& cameras,
                                   std::uint64_t generation) {
    const float aspect = cameras.front().aspect;
    const int width = options_.depth_width;
    const int height = std::max(1, static_cast<int>(std::lround(width / aspect)));
    if (height != depth_height_ || !depth_maps_) {
        depth_maps_ = Texture::create(GL_TEXTURE_2D_ARRAY);
        glTextureStorage3D(depth_maps_.id(), 1, GL_DEPTH_COMPONENT32F, width, height, kDepthLayers);
        glTextureParameteri(depth_maps_.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTextureParameteri(depth_maps_.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTextureParameteri(depth_maps_.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTextureParameteri(depth_maps_.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        depth_height_ = height;
        layers_.assign(kDepthLayers, DepthLayer{});
        pyramid_.resize(width, height, static_cast<int>(kDepthLayers));
    }
    ++runs_;
    view_proj_.clear();
    near_far_.clear();
    layer_.clear();
    const Scene& s = scene.scene();
    const float radius = s.bounds().radius();
    ScopedGlState saved;
    bool target_bound = false;
    for (const CameraPose& pose : cameras) {
        const Camera c = camera_of_pose(pose, s);
        std::size_t use = kDepthLayers;
        for (std::size_t j = 0; j < kDepthLayers && use == kDepthLayers; ++j)
            if (layers_[j].scene == &scene && layers_[j].generation == generation &&
                serves(layers_[j], c, pose.aspect, radius))
                use = j;
        if (use < kDepthLayers) {
            ++reused_;
        } else {
            // The layer used longest ago (an empty one first); never one this run uses.
            use = 0;
            for (std::size_t j = 1; j < kDepthLayers; ++j)
                if (layers_[j].last_used < layers_[use].last_used) use = j;
            if (!target_bound) {
                glBindFramebuffer(GL_FRAMEBUFFER, fbo_.id());
                glNamedFramebufferDrawBuffer(fbo_.id(), GL_NONE);
                glViewport(0, 0, width, height);
                glEnable(GL_DEPTH_TEST);
                glDepthFunc(GL_LESS);
                glDepthMask(GL_TRUE);
                target_bound = true;
            }
            DepthLayer& layer = layers_[use];
            layer = DepthLayer{&scene, generation, c, pose.aspect, projection_matrix(c, pose.aspect) * view_matrix(c), 0};
            glNamedFramebufferTextureLayer(fbo_.id(), GL_DEPTH_ATTACHMENT, depth_maps_.id(), 0, static_cast<GLint>(use));
            glClear(GL_DEPTH_BUFFER_BIT);
            // Culled as the viewers cull: texels behind a face they cull are what they see.
            depth_pass_.draw(scene, layer.view_proj);
            if (options_.cull_tiles) pyramid_.build(depth_maps_.id(), static_cast<int>(use));
            ++drawn_;
        }
        DepthLayer& layer = layers_[use];
        if (layer.last_used == runs_) continue;   // already tested this run
        layer.last_used = runs_;
        // The map's own camera is what the texels are tested against.
        view_proj_.push_back(layer.view_proj);
        near_far_.emplace_back(layer.camera.znear, layer.camera.zfar);
        layer_.push_back(static_cast<GLint>(use));
    }
}

void VrlmMarker::run(const GpuScene& scene, const TexelGBuffer& tsg, const FramePlan& plan,
                     const std::vector<CameraPose>& cameras, GLuint stale, GLuint texel_list, StageTimer* timer) {
    StageScope stage(timer, "mark");
    if (tsg.generation() != valid_generation_) list_valid_texels(tsg);
    const bool use_cameras = plan.mark_visible && !cameras.empty();
    drawn_ = reused_ = 0;
    if (use_cameras)
        render_depth_maps(scene,
                          std::vector<CameraPose>(cameras.begin(),
                                                  cameras.begin() + std::min<std::size_t>(kMaxMarkCameras, cameras.size())),
                          tsg.generation());
    const int camera_count = use_cameras ? static_cast<int>(view_proj_.size()) : 0;
    if (use_cameras) {
        glBindTextureUnit(20, depth_maps_.id());
        glBindTextureUnit(21, pyramid_.texture());
        set_camera_uniforms(mark_program_, scene.scene(), cameras.front().yfov);
        set_camera_uniforms(tiles_program_, scene.scene(), cameras.front().yfov);
    }
    mark_program_.set("u_camera_count", camera_count);
    tiles_program_.set("u_camera_count", camera_count);
    // Texels of the tiles not visited are unmarked and, when the cameras
    // are tested, out of view.
    clear();
    if (use_cameras) clear_in_view();

    // The tiles to visit (the header is the texel pass's indirect dispatch).
    const std::vector<glm::uvec4> candidates = candidate_tiles(plan, use_cameras);
    const GLuint header[kVisitHeader / sizeof(GLuint)] = {0, 0, 1, 0, 0, 0, 0, 0};
    glNamedBufferSubData(visit_.id(), 0, sizeof(header), header);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, visit_.id());
    if (!candidates.empty()) {
        glNamedBufferSubData(candidates_.id(), 0, static_cast<GLsizeiptr>(candidates.size() * sizeof(glm::uvec4)),
                             candidates.data());
        tiles_program_.use();
        tiles_program_.set("u_candidate_count", static_cast<int>(candidates.size()));
        glProgramUniform2i(tiles_program_.id(), tiles_program_.location("u_map_size"), options_.depth_width, depth_height_);
        tiles_program_.set("u_pyramid_levels", pyramid_.levels());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, boxes_.id());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, candidates_.id());
        glDispatchCompute(static_cast<GLuint>((candidates.size() + 63) / 64), 1, 1);
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_COMMAND_BARRIER_BIT);
    }

    mark_program_.use();
    mark_program_.set("u_all", plan.trace_all ? 1 : 0);
    mark_program_.set("u_visible_diffuse", plan.visible_diffuse ? 1 : 0);
    mark_program_.set("u_visible_specular", plan.visible_specular ? 1 : 0);
    glProgramUniform2i(mark_program_.id(), mark_program_.location("u_fill_rows"), plan.fill_row_begin, plan.fill_row_end);
    tsg.bind();
    glBindImageTexture(0, markmap_.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_R8UI);
    glBindImageTexture(1, stale, 0, GL_FALSE, 0, GL_READ_ONLY, GL_R8UI);
    glBindImageTexture(2, in_view_.id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_R8UI);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, texel_list);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, valid_.id());
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, visit_.id());
    glDispatchComputeIndirect(0);
    glBindBuffer(GL_DISPATCH_INDIRECT_BUFFER, 0);
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT | GL_COMMAND_BARRIER_BIT);
}

void VrlmMarker::set_camera_uniforms(const Program& program, const Scene& scene, float yfov) const {
    glProgramUniformMatrix4fv(program.id(), program.location("u_view_proj"), static_cast<GLsizei>(view_proj_.size()),
                              GL_FALSE, &view_proj_[0][0][0]);
    glProgramUniform2fv(program.id(), program.location("u_near_far"), static_cast<GLsizei>(near_far_.size()),
                        &near_far_[0][0]);
    glProgramUniform1iv(program.id(), program.location("u_layer"), static_cast<GLsizei>(layer_.size()), layer_.data());
    program.set("u_depth_bias", depth_bias(scene.bounds().radius()));
    // One depth-map pixel covers 2 tan(fov/2) d / height of surface.
    program.set("u_depth_slope", options_.depth_pixels * 2.0f * std::tan(yfov * 0.5f) / static_cast<float>(depth_height_));
}

std::size_t VrlmMarker::texels_visited() const {
    GLuint texels = 0;
    if (!visit_) return 0;   // no run yet
    glGetNamedBufferSubData(visit_.id(), 4 * sizeof(GLuint), sizeof(GLuint), &texels);
    return texels;
}

void VrlmMarker::clear() {
    const GLuint zero = 0;
    glClearTexImage(markmap_.id(), 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
}

void VrlmMarker::clear_in_view() {
    const GLuint zero = 0;
    glClearTexImage(in_view_.id(), 0, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
}

namespace {
std::vector<std::uint8_t> read_r8ui(GLuint texture, int resolution) {
    std::vector<std::uint8_t> out(static_cast<std::size_t>(resolution) * resolution);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(texture, 0, GL_RED_INTEGER, GL_UNSIGNED_BYTE, static_cast<GLsizei>(out.size()), out.data());
    return out;
}
}  // namespace

std::vector<std::uint8_t> VrlmMarker::read_markmap() const { return read_r8ui(markmap_.id(), resolution_); }
std::vector<std::uint8_t> VrlmMarker::read_in_view() const { return read_r8ui(in_view_.id(), resolution_); }

}  // namespace lc
