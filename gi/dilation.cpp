#include "gi/dilation.h"

#include <stdexcept>
#include <string>

namespace lc {

namespace {
constexpr int kGroup = 8, kListGroup = 64;
}  // namespace

Dilation::Dilation(int resolution)
    : resolution_(resolution),
      seed_({{GL_COMPUTE_SHADER, "dilate_seed.comp"}}),
      levels_({{GL_COMPUTE_SHADER, "dilate_levels.comp"}}),
      apply_({{GL_COMPUTE_SHADER, "dilate.comp"}}),
      filled_(Texture::create(GL_TEXTURE_2D)),
      level_(Texture::create(GL_TEXTURE_2D)),
      counts_(Buffer::create()),
      list_(Buffer::create()) {
    glTextureStorage2D(filled_.id(), 1, GL_R8, resolution, resolution);
    glTextureStorage2D(level_.id(), 1, GL_R8UI, resolution, resolution);
    const float zero[4] = {0, 0, 0, 0};
    glClearTexImage(filled_.id(), 0, GL_RED, GL_FLOAT, zero);
    glNamedBufferStorage(counts_.id(), 2 * sizeof(GLuint), nullptr, GL_DYNAMIC_STORAGE_BIT);
    glNamedBufferStorage(list_.id(), static_cast<GLsizeiptr>(resolution) * resolution * sizeof(GLuint), nullptr, 0);
    for (const Program* p : {&seed_, &levels_, &apply_}) p->set("u_resolution", resolution_);
}

void Dilation::rebuild(int levels) {
    const GLuint zero[2] = {0, 0};
    glNamedBufferSubData(counts_.id(), 0, sizeof(zero), zero);
    levels_.use();
    levels_.set("u_zero_pass", levels + 1);
    glBindImageTexture(3, filled_.id(), 0, GL_FALSE, 0, GL_READ_ONLY, GL_R8);
    glBindImageTexture(4, level_.id(), 0, GL_FALSE, 0, GL_READ_WRITE, GL_R8UI);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, counts_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, list_.id());
    const GLuint groups = (resolution_ + kGroup - 1) / kGroup;
    level_end_.clear();
    for (int pass = 0; pass <= levels + 1; ++pass) {
        levels_.set("u_pass", pass);
        glDispatchCompute(groups, groups, 1);
        glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
        if (pass == 0) continue;
        GLuint counts[2];
        glGetNamedBufferSubData(counts_.id(), 0, sizeof(counts), counts);
        level_end_.push_back(counts[1]);
    }
    list_size_ = level_end_.back();
    built_levels_ = levels;
    ++rebuilds_;
}

void Dilation::run(const TexelGBuffer& tsg, GLuint buried, GLuint lightmap, int steps, StageTimer* timer,
                   const char* stage_name) {
    StageScope stage(timer, stage_name);
    if (steps <= 0) return;
    const int levels = steps + (steps % 2);
    // Levels live in an R8UI texture, 255 meaning "not filled".
    if (levels > 250) throw std::invalid_argument("dilation: at most 250 steps, got " + std::to_string(steps));
    const GLuint zero[2] = {0, 0};
    glNamedBufferSubData(counts_.id(), 0, sizeof(zero), zero);
    seed_.use();
    tsg.bind();
    glBindImageTexture(1, buried, 0, GL_FALSE, 0, GL_READ_ONLY, GL_R8);
    glBindImageTexture(3, filled_.id(), 0, GL_FALSE, 0, GL_READ_WRITE, GL_R8);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, counts_.id());
    const GLuint groups = (resolution_ + kGroup - 1) / kGroup;
    glDispatchCompute(groups, groups, 1);
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    GLuint changed = 0;
    glGetNamedBufferSubData(counts_.id(), 0, sizeof(changed), &changed);
    if (changed > 0 || levels != built_levels_) rebuild(levels);

    apply_.use();
    glBindImageTexture(0, lightmap, 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA16F);
    glBindImageTexture(4, level_.id(), 0, GL_FALSE, 0, GL_READ_ONLY, GL_R8UI);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, list_.id());
    GLuint begin = 0;
    for (std::size_t k = 0; k < level_end_.size(); ++k) {
        const GLuint end = level_end_[k];
        // Levels 1..levels, then the zero list (level 0 in the shader).
        const GLuint level = k + 1 < level_end_.size() ? static_cast<GLuint>(k + 1) : 0u;
        if (end > begin) {
            glProgramUniform1ui(apply_.id(), apply_.location("u_first"), begin);
            glProgramUniform1ui(apply_.id(), apply_.location("u_count"), end - begin);
            glProgramUniform1ui(apply_.id(), apply_.location("u_level_of_list"), level);
            glDispatchCompute((end - begin + kListGroup - 1) / kListGroup, 1, 1);
            glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
        }
        begin = end;
    }
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);
}

}  // namespace lc
