// Dead reckoning of the client's camera: from the poses a client reports
// (with its timestamps), predict the poses of its next two frames so that
// VRLM can mark texels before they come into view. Plain C++, no GL.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include <array>
#include <deque>

namespace lc {

struct CameraPose {
    double time = 0.0;               // client timestamp, seconds
    glm::vec3 position{0.0f};
    glm::quat orientation{1, 0, 0, 0};   // camera-to-world; the camera looks down its -z
    float yfov = 0.8726646f;         // radians
    float aspect = 16.0f / 9.0f;

    glm::vec3 forward() const { return orientation * glm::vec3(0, 0, -1); }
    glm::vec3 up() const { return orientation * glm::vec3(0, 1, 0); }
};

// A pose looking from `eye` at `target` (up +y unless nearly vertical).
CameraPose pose_looking_at(double time, const glm::vec3& eye, const glm::vec3& target, float yfov, float aspect);

struct DeadReckoningOptions {
    int window = 4;                  // poses used for the velocity fit (>= 2)
    double default_interval = 1.0 / 30.0;   // frame interval before two poses arrived
    double max_interval = 0.5;       // longer gaps (a stall) do not count as a frame interval
};

class DeadReckoning {
public:
    explicit DeadReckoning(DeadReckoningOptions options = {});

    // Poses with a non-increasing timestamp or non-finite values are ignored
    // (returns false), so a misbehaving client cannot break prediction.
    bool add(const CameraPose& pose);
    void reset() { history_.clear(); }

    bool empty() const { return history_.empty(); }
    const CameraPose& latest() const { return history_.back(); }
    // Median of the recent frame intervals.
    double frame_interval() const;
    glm::vec3 linear_velocity() const;    // units per second, least-squares over the window
    glm::vec3 angular_velocity() const;   // radians per second (axis * rate), world space

    // The poses at latest().time + k * frame_interval(), k = 1, 2.
    std::array<CameraPose, 2> predict() const;
    CameraPose predict_at(double time) const;

private:
    DeadReckoningOptions options_;
    std::deque<CameraPose> history_;
};

}  // namespace lc
