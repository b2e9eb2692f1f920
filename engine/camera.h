// Camera matrices and the ways a command picks its camera.
#pragma once

#include "engine/scene.h"

#include <optional>
#include <string_view>

namespace lc {

glm::mat4 view_matrix(const Camera& camera);
// Right-handed, OpenGL clip space (z in [-1,1]); zfar 0 means derived from
// the scene by the caller (see choose_camera).
glm::mat4 projection_matrix(const Camera& camera, float aspect);

// A camera looking from `eye` at `target`; up is +y unless nearly parallel.
Camera look_at(const glm::vec3& eye, const glm::vec3& target, float yfov_radians);

// A camera framing the whole scene from the front and slightly above.
Camera framing_camera(const Scene& scene);

struct CameraChoice {
    std::optional<int> index;                 // --camera-index
    std::optional<std::pair<glm::vec3, glm::vec3>> look_at;  // --look-at eye, target
    std::optional<float> yfov_degrees;        // --fov
};

// --look-at wins over --camera-index; without either, the scene's first
// camera, else framing_camera(). Near and far planes are fitted to the scene.
// Throws std::invalid_argument for a camera index the scene lacks.
Camera choose_camera(const Scene& scene, const CameraChoice& choice);

}  // namespace lc
