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

void VrlmMarker::render_depth_maps(const GpuScene& scene, const std::vector<CameraPose>& cameras) {
    const float aspect = cameras.front().aspect;
    const int width = options_.depth_width;
    const int height = std::max(1, static_cast<int>(std::lround(width / aspect)));
    if (height != depth_height_ || !depth_maps_) {
        depth_maps_ = Texture::create(GL_TEXTURE_2D_ARRAY);
        glTextureStorage3D(depth_maps_.id(), 1, GL_DEPTH_COMPONENT32F, width, height, kMaxMarkCameras);
        glTextureParameteri(depth_maps_.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTextureParameteri(depth_maps_.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTextureParameteri(depth_maps_.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTextureParameteri(depth_maps_.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        depth_height_ = height;
    }
    ScopedGlState saved;
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_.id());
    glNamedFramebufferDrawBuffer(fbo_.id(), GL_NONE);
    glViewport(0, 0, width, height);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    view_proj_.clear();
    near_far_.clear();
    const Scene& s = scene.scene();
    for (std::size_t i = 0; i < cameras.size(); ++i) {
        const Camera c = camera_of_pose(cameras[i], s);
        const glm::mat4 vp = projection_matrix(c, cameras[i].aspect) * view_matrix(c);
        view_proj_.push_back(vp);
        near_far_.emplace_back(c.znear, c.zfar);
        glNamedFramebufferTextureLayer(fbo_.id(), GL_DEPTH_ATTACHMENT, depth_maps_.id(), 0, static_cast<GLint>(i));
        glClear(GL_DEPTH_BUFFER_BIT);
        // Culled as the viewers cull: texels behind a face they cull are what they see.
        depth_pass_.draw(scene, vp);
    }
}

void VrlmMarker::run(const GpuScene& scene, const TexelGBuffer& tsg, const FramePlan& plan,
                     const std::vector<CameraPose>& cameras, GLuint stale, GLuint texel_list, StageTimer* timer) {
    StageScope stage(timer, "mark");
    if (tsg.generation() != valid_generation_) list_valid_texels(tsg);
    const bool use_cameras = plan.mark_visible && !cameras.empty();
    if (use_cameras) render_depth_maps(scene, std::vector<CameraPose>(cameras.begin(), cameras.begin() + std::min<std::size_t>(kMaxMarkCameras, cameras.size())));
    mark_program_.use();
    mark_program_.set("u_camera_count", use_cameras ? static_cast<int>(view_proj_.size()) : 0);
    if (use_cameras) {
        glProgramUniformMatrix4fv(mark_program_.id(), mark_program_.location("u_view_proj"),
                                  static_cast<GLsizei>(view_proj_.size()), GL_FALSE, &view_proj_[0][0][0]);
        glProgramUniform2fv(mark_program_.id(), mark_program_.location("u_near_far"),
                            static_cast<GLsizei>(near_far_.size()), &near_far_[0][0]);
        glBindTextureUnit(20, depth_maps_.id());
        const float bias = options_.depth_bias > 0.0f ? options_.depth_bias : 0.002f * scene.scene().bounds().radius();
        mark_program_.set("u_depth_bias", bias);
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
