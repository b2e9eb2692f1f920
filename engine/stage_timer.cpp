#include "engine/stage_timer.h"

#include "engine/gl_context.h"

#include <stdexcept>
#include <string>

namespace lc {

StageTimer::StageTimer() : software_(software_gl_renderer()) {}

StageTimer::~StageTimer() {
    for (const Pending& p : pending_) {
        glDeleteQueries(1, &p.begin);
        glDeleteQueries(1, &p.end);
    }
    if (!free_queries_.empty()) glDeleteQueries(static_cast<GLsizei>(free_queries_.size()), free_queries_.data());
}

void StageTimer::begin(const std::string& stage) {
    if (!current_.empty()) throw std::logic_error("StageTimer: stage '" + stage + "' begun inside '" + current_ + "'");
    current_ = stage;
    current_query_ = take_query();
    glQueryCounter(current_query_, GL_TIMESTAMP);
    started_ = std::chrono::steady_clock::now();
}

GLuint StageTimer::take_query() {
    if (free_queries_.empty()) {
        GLuint q = 0;
        glGenQueries(1, &q);
        return q;
    }
    const GLuint q = free_queries_.back();
    free_queries_.pop_back();
    return q;
}

void StageTimer::end() {
    const GLuint end_query = take_query();
    glQueryCounter(end_query, GL_TIMESTAMP);
    // Wait for the stage: drivers that defer rasterization (llvmpipe bins
    // draws until a flush) would otherwise bill it to a later stage.
    glFinish();
    StageTime& t = totals_[current_];
    const double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started_).count();
    t.cpu_ms += wall;
    if (software_) t.gpu_ms += wall;
    t.runs += 1;
    pending_.push_back({current_, current_query_, end_query});
    current_.clear();
}

const std::map<std::string, StageTime>& StageTimer::totals() {
    for (const Pending& p : pending_) {
        GLuint64 t0 = 0, t1 = 0;
        glGetQueryObjectui64v(p.begin, GL_QUERY_RESULT, &t0);
        glGetQueryObjectui64v(p.end, GL_QUERY_RESULT, &t1);
        if (!software_) totals_[p.stage].gpu_ms += t1 > t0 ? (t1 - t0) * 1e-6 : 0.0;
        free_queries_.push_back(p.begin);
        free_queries_.push_back(p.end);
    }
    pending_.clear();
    return totals_;
}

void StageTimer::reset() {
    totals();
    totals_.clear();
}

}  // namespace lc
