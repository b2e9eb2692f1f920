// Builds procedural meshes (quads, boxes) for the built-in scenes and tests.
#pragma once

#include "engine/scene.h"

namespace lc {

class MeshBuilder {
public:
    explicit MeshBuilder(std::string name, int material) { mesh_.name = std::move(name); mesh_.material = material; }

    // A flat quad a, b, c, d (counter-clockwise seen from the front), split into
    // `divisions` x `divisions` cells; uv0 spans [0,1]^2.
    MeshBuilder& quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, int divisions = 1);
    // An axis-aligned box [lo, hi] turned by `yaw` radians about +y around its
    // centre, faces pointing out; `bottom` false leaves the floor face out.
    MeshBuilder& box(glm::vec3 lo, glm::vec3 hi, float yaw = 0.0f, bool bottom = true);

    Mesh build() const { return mesh_; }

private:
    Mesh mesh_;
};

}  // namespace lc
