#include "gi/vrlm_marker.h"

#include "engine/camera.h"
#include "engine/gl_state.h"

#include <algorithm>
#include <cmath>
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
    // would interleave distant tiles).
    const int n = resolution_;
    const std::vector<float> position = tsg.read_position();
    std::vector<GLuint> list(1, 0);
    for (int ty = 0; ty < n; ty += 8)
        for (int tx = 0; tx < n; tx += 8)
            for (int y = ty; y < std::min(n, ty + 8); ++y)
                for (int x = tx; x < std::min(n, tx + 8); ++x)
                    if (position[(static_cast<std::size_t>(y) * n + x) * 4 + 3] > 0.0f)
                        list.push_back(static_cast<GLuint>(x) | (static_cast<GLuint>(y) << 16));
    list[0] = static_cast<GLuint>(list.size() - 1);
    glNamedBufferSubData(valid_.id(), 0, static_cast<GLsizeiptr>(list.size() * sizeof(GLuint)), list.data());
    valid_count_ = list.size() - 1;
    valid_generation_ = tsg.generation();
    clear();   // texels that lost their surface keep no mark
    clear_in_view();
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
    mark_program_.use();
    mark_program_.set("u_camera_count", use_cameras ? static_cast<int>(view_proj_.size()) : 0);
    if (use_cameras) {
        glProgramUniformMatrix4fv(mark_program_.id(), mark_program_.location("u_view_proj"),
                                  static_cast<GLsizei>(view_proj_.size()), GL_FALSE, &view_proj_[0][0][0]);
        glProgramUniform2fv(mark_program_.id(), mark_program_.location("u_near_far"),
                            static_cast<GLsizei>(near_far_.size()), &near_far_[0][0]);
        glProgramUniform1iv(mark_program_.id(), mark_program_.location("u_layer"), static_cast<GLsizei>(layer_.size()),
                            layer_.data());
        glBindTextureUnit(20, depth_maps_.id());
        mark_program_.set("u_depth_bias", depth_bias(scene.scene().bounds().radius()));
        // One depth-map pixel covers 2 tan(fov/2) d / height of surface.
        mark_program_.set("u_depth_slope", options_.depth_pixels * 2.0f * std::tan(cameras.front().yfov * 0.5f) /
                                               static_cast<float>(depth_height_));
    }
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
    if (valid_count_ > 0) glDispatchCompute(static_cast<GLuint>((valid_count_ + 63) / 64), 1, 1);
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT | GL_COMMAND_BARRIER_BIT);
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
