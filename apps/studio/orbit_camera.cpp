#include "apps/studio/orbit_camera.h"

#include <algorithm>
#include <cmath>

namespace lc {

void OrbitCamera::reset(const Scene& scene, const Camera& start) {
    const Bounds b = scene.bounds();
    scale_ = std::max(b.radius(), 1e-3f);
    const glm::vec3 f = glm::normalize(start.forward);
    distance_ = std::max(glm::dot(b.center() - start.position, f), 0.1f * scale_);
    target_ = start.position + f * distance_;
    pitch_ = std::asin(std::clamp(f.y, -1.0f, 1.0f));
    yaw_ = std::atan2(f.x, -f.z);
    yfov_ = start.yfov;
    ++version_;
}

glm::vec3 OrbitCamera::forward() const {
    return {std::sin(yaw_) * std::cos(pitch_), std::sin(pitch_), -std::cos(yaw_) * std::cos(pitch_)};
}

glm::vec3 OrbitCamera::eye() const { return target_ - forward() * distance_; }

void OrbitCamera::orbit(float dx, float dy) {
    if (dx == 0.0f && dy == 0.0f) return;
    yaw_ += dx * 0.005f;
    pitch_ = std::clamp(pitch_ - dy * 0.005f, -1.5f, 1.5f);
    ++version_;
}

void OrbitCamera::pan(float dx, float dy) {
    if (dx == 0.0f && dy == 0.0f) return;
    const glm::vec3 f = forward();
    const glm::vec3 right = glm::normalize(glm::cross(f, glm::vec3(0, 1, 0)));
    const glm::vec3 up = glm::cross(right, f);
    const float k = distance_ * 0.0015f;
    target_ += (-dx * right + dy * up) * k;
    ++version_;
}

void OrbitCamera::dolly(float wheel) {
    if (wheel == 0.0f) return;
    distance_ = std::clamp(distance_ * std::pow(0.9f, wheel), 1e-3f * scale_, 20.0f * scale_);
    ++version_;
}

void OrbitCamera::fly(const glm::vec3& move, float dt, bool fast) {
    if (move == glm::vec3(0.0f) || dt <= 0.0f) return;
    const glm::vec3 f = forward();
    const glm::vec3 right = glm::normalize(glm::cross(f, glm::vec3(0, 1, 0)));
    const float speed = scale_ * 0.5f * (fast ? 3.0f : 1.0f);
    target_ += (move.x * right + move.y * glm::vec3(0, 1, 0) + move.z * f) * speed * std::min(dt, 0.1f);
    ++version_;
}

CameraPose OrbitCamera::pose(double time, float aspect) const {
    return pose_looking_at(time, eye(), target_, yfov_, aspect);
}

}  // namespace lc
