#include "engine/camera.h"

#include "engine/log.h"

#include <glm/gtc/matrix_transform.hpp>

#include <stdexcept>

namespace lc {

glm::mat4 view_matrix(const Camera& c) { return glm::lookAt(c.position, c.position + c.forward, c.up); }

glm::mat4 projection_matrix(const Camera& c, float aspect) {
    const float zfar = c.zfar > c.znear ? c.zfar : c.znear * 1e4f;
    return glm::perspective(c.yfov, aspect, c.znear, zfar);
}

Camera look_at(const glm::vec3& eye, const glm::vec3& target, float yfov) {
    Camera c;
    c.position = eye;
    glm::vec3 f = target - eye;
    if (!(glm::length(f) > 0.0f)) throw std::invalid_argument("look-at: eye and target are the same point");
    c.forward = glm::normalize(f);
    glm::vec3 up(0, 1, 0);
    if (std::abs(glm::dot(up, c.forward)) > 0.999f) up = glm::vec3(0, 0, -1);
    c.up = glm::normalize(up - glm::dot(up, c.forward) * c.forward);
    c.yfov = yfov;
    c.name = "look-at";
    return c;
}

Camera framing_camera(const Scene& scene) {
    const Bounds b = scene.bounds();
    const float r = std::max(b.radius(), 1e-6f);
    const float yfov = glm::radians(50.0f);
    const glm::vec3 dir = glm::normalize(glm::vec3(0.0f, 0.35f, 1.0f));
    Camera c = look_at(b.center() + dir * (r / std::sin(yfov * 0.5f)), b.center(), yfov);
    c.name = "framing";
    return c;
}

// Near/far from the camera's distance to the scene bounds, so that tiny and
// huge scenes keep depth precision.
static void fit_clip_planes(Camera& c, const Scene& scene) {
    const Bounds b = scene.bounds();
    const float r = std::max(b.radius(), 1e-6f);
    const float dist = glm::length(b.center() - c.position);
    const float far = dist + r * 1.05f;
    if (c.zfar <= c.znear) c.zfar = far;
    c.zfar = std::max(c.zfar, c.znear * 2.0f);
    // Keep far/near below ~1e5 for a 24-bit depth buffer.
    c.znear = std::max(c.znear, c.zfar * 1e-5f);
    if (dist > r * 1.05f) c.znear = std::max(c.znear, (dist - r * 1.05f) * 0.5f);
    c.znear = std::min(c.znear, c.zfar * 0.5f);
}

Camera choose_camera(const Scene& scene, const CameraChoice& choice) {
    Camera c;
    const float default_fov = glm::radians(50.0f);
    if (choice.look_at) {
        c = look_at(choice.look_at->first, choice.look_at->second, default_fov);
        c.znear = 0.0f;
        c.zfar = 0.0f;
    } else if (choice.index) {
        if (*choice.index < 0 || *choice.index >= static_cast<int>(scene.cameras.size()))
            throw std::invalid_argument(cat("--camera-index ", *choice.index, ": the scene has ",
                                            scene.cameras.size(), " camera(s)"));
        c = scene.cameras[*choice.index];
    } else if (!scene.cameras.empty()) {
        c = scene.cameras.front();
    } else {
        c = framing_camera(scene);
        c.znear = 0.0f;
        c.zfar = 0.0f;
    }
    if (choice.yfov_degrees) {
        if (!(*choice.yfov_degrees > 0.0f && *choice.yfov_degrees < 179.0f))
            throw std::invalid_argument("--fov must be between 0 and 179 degrees");
        c.yfov = glm::radians(*choice.yfov_degrees);
    }
    if (c.znear <= 0.0f) c.znear = 1e-6f;
    fit_clip_planes(c, scene);
    return c;
}

}  // namespace lc
