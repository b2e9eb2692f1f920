#include "gi/dead_reckoning.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace lc {
namespace {

bool finite(const CameraPose& p) {
    const float s = p.position.x + p.position.y + p.position.z + p.orientation.w + p.orientation.x +
                    p.orientation.y + p.orientation.z + p.yfov + p.aspect;
    return std::isfinite(p.time) && std::isfinite(s) && glm::length(p.orientation) > 1e-6f && p.yfov > 0.0f &&
           p.aspect > 0.0f;
}

// Rotation vector (axis * angle) of a unit quaternion, shortest way round.
glm::vec3 rotation_vector(glm::quat q) {
    if (q.w < 0.0f) q = -q;
    const glm::vec3 v(q.x, q.y, q.z);
    const float s = glm::length(v);
    if (s < 1e-9f) return 2.0f * v;
    return v * (2.0f * std::atan2(s, q.w) / s);
}

glm::quat from_rotation_vector(const glm::vec3& r) {
    const float angle = glm::length(r);
    if (angle < 1e-9f) return glm::quat(1, 0, 0, 0);
    return glm::angleAxis(angle, r / angle);
}

}  // namespace

CameraPose pose_looking_at(double time, const glm::vec3& eye, const glm::vec3& target, float yfov, float aspect) {
    CameraPose p;
    p.time = time;
    p.position = eye;
    glm::vec3 f = glm::normalize(target - eye);
    glm::vec3 up = std::abs(f.y) > 0.999f ? glm::vec3(0, 0, -1) : glm::vec3(0, 1, 0);
    glm::vec3 right = glm::normalize(glm::cross(f, up));
    up = glm::cross(right, f);
    p.orientation = glm::quat_cast(glm::mat3(right, up, -f));
    p.yfov = yfov;
    p.aspect = aspect;
    return p;
}

DeadReckoning::DeadReckoning(DeadReckoningOptions options) : options_(options) {
    options_.window = std::max(options_.window, 2);
}

bool DeadReckoning::add(const CameraPose& pose) {
    if (!finite(pose)) return false;
    if (!history_.empty() && !(pose.time > history_.back().time)) return false;
    CameraPose p = pose;
    p.orientation = glm::normalize(p.orientation);
    history_.push_back(p);
    while (history_.size() > static_cast<std::size_t>(std::max(options_.window, 8))) history_.pop_front();
    return true;
}

double DeadReckoning::frame_interval() const {
    std::vector<double> gaps;
    for (std::size_t i = 1; i < history_.size(); ++i) {
        const double dt = history_[i].time - history_[i - 1].time;
        if (dt > 0.0 && dt <= options_.max_interval) gaps.push_back(dt);
    }
    if (gaps.empty()) return options_.default_interval;
    std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
    return gaps[gaps.size() / 2];
}

glm::vec3 DeadReckoning::linear_velocity() const {
    const std::size_t n = std::min<std::size_t>(history_.size(), options_.window);
    if (n < 2) return glm::vec3(0.0f);
    // Least-squares slope of position over time on the last n poses: one
    // noisy pose moves the estimate by 1/n, not all of it.
    const std::size_t first = history_.size() - n;
    double mean_t = 0.0;
    glm::dvec3 mean_p(0.0);
    for (std::size_t i = first; i < history_.size(); ++i) {
        mean_t += history_[i].time;
        mean_p += glm::dvec3(history_[i].position);
    }
    mean_t /= n;
    mean_p /= double(n);
    double stt = 0.0;
    glm::dvec3 stp(0.0);
    for (std::size_t i = first; i < history_.size(); ++i) {
        const double dt = history_[i].time - mean_t;
        stt += dt * dt;
        stp += dt * (glm::dvec3(history_[i].position) - mean_p);
    }
    return stt > 0.0 ? glm::vec3(stp / stt) : glm::vec3(0.0f);
}

glm::vec3 DeadReckoning::angular_velocity() const {
    const std::size_t n = std::min<std::size_t>(history_.size(), options_.window);
    if (n < 2) return glm::vec3(0.0f);
    // Same fit on rotation vectors relative to the newest orientation.
    const std::size_t first = history_.size() - n;
    const glm::quat inv_last = glm::inverse(history_.back().orientation);
    double mean_t = 0.0;
    glm::dvec3 mean_r(0.0);
    std::vector<glm::dvec3> r(n);
    for (std::size_t i = 0; i < n; ++i) {
        r[i] = glm::dvec3(rotation_vector(history_[first + i].orientation * inv_last));
        mean_t += history_[first + i].time;
        mean_r += r[i];
    }
    mean_t /= n;
    mean_r /= double(n);
    double stt = 0.0;
    glm::dvec3 str(0.0);
    for (std::size_t i = 0; i < n; ++i) {
        const double dt = history_[first + i].time - mean_t;
        stt += dt * dt;
        str += dt * (r[i] - mean_r);
    }
    return stt > 0.0 ? glm::vec3(str / stt) : glm::vec3(0.0f);
}

CameraPose DeadReckoning::predict_at(double time) const {
    if (history_.empty()) return CameraPose{};
    CameraPose p = history_.back();
    const float dt = static_cast<float>(time - p.time);
    p.time = time;
    p.position += linear_velocity() * dt;
    p.orientation = glm::normalize(from_rotation_vector(angular_velocity() * dt) * p.orientation);
    return p;
}

std::array<CameraPose, 2> DeadReckoning::predict() const {
    const double dt = frame_interval();
    const double t = history_.empty() ? 0.0 : history_.back().time;
    return {predict_at(t + dt), predict_at(t + 2.0 * dt)};
}

}  // namespace lc
