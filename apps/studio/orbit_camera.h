// The studio's viewer: orbit around a target (left drag), pan (right or
// middle drag), dolly (wheel), and fly (W/A/S/D, Q/E down/up, Shift faster).
#pragma once

#include "engine/scene.h"
#include "gi/dead_reckoning.h"

namespace lc {

class OrbitCamera {
public:
    // Starts from `start` (the scene's camera or a framing one), orbiting a
    // target in front of it at the distance of the scene's centre.
    void reset(const Scene& scene, const Camera& start);

    void orbit(float dx_pixels, float dy_pixels);
    void pan(float dx_pixels, float dy_pixels);
    void dolly(float wheel_steps);
    // `move`: camera-space direction (x right, y up, z forward), unit-free; `dt` seconds.
    void fly(const glm::vec3& move, float dt, bool fast);

    glm::vec3 eye() const;
    glm::vec3 forward() const;
    const glm::vec3& target() const { return target_; }
    float yfov() const { return yfov_; }
    // Incremented on every change, so callers send a pose only when it moved.
    unsigned version() const { return version_; }

    CameraPose pose(double time, float aspect) const;

private:
    glm::vec3 target_{0.0f};
    float yaw_ = 0.0f, pitch_ = 0.0f, distance_ = 1.0f;
    float yfov_ = 0.8726646f;
    float scale_ = 1.0f;   // scene radius: pan and fly speeds follow it
    unsigned version_ = 0;
};

}  // namespace lc
