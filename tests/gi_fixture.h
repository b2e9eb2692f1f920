// Bakes a scene's lightmap the way `lightcast bake` does, for GI tests.
#pragma once

#include "engine/atlas.h"
#include "engine/gpu_scene.h"
#include "engine/light_set.h"
#include "engine/mesh_builder.h"
#include "gi/dead_reckoning.h"
#include "gi/lightmap_baker.h"
#include "gi/reference_tracer.h"
#include "tests/gl_fixture.h"

#include <memory>

namespace lc::test {

struct BakedScene {
    Scene scene;
    std::unique_ptr<GpuScene> gpu;
    std::unique_ptr<LightSet> lights;
    std::unique_ptr<LightmapBaker> baker;
    BakeStats stats;
    FloatImage lightmap;    // RGBA, texel rows in UV order
    FloatImage positions;   // TSG position + validity, same layout
};

inline FloatImage read_texture(GLuint texture, int size) {
    FloatImage img;
    img.width = img.height = size;
    img.rgba.resize(static_cast<std::size_t>(size) * size * 4);
    glGetTextureImage(texture, 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(img.rgba.size() * sizeof(float)), img.rgba.data());
    return img;
}

// Bake options for a small test scene; `camera`: the view point of the specular part.
inline BakeOptions bake_options(int lightmap, int voxels, glm::vec3 camera) {
    BakeOptions o;
    o.lightmap = lightmap;
    o.voxels = voxels;
    o.camera_position = camera;
    return o;
}

inline std::unique_ptr<BakedScene> bake_scene(Scene scene, BakeOptions options) {
    gl_context();
    auto b = std::make_unique<BakedScene>();
    b->scene = std::move(scene);
    AtlasOptions atlas;
    atlas.resolution = options.lightmap;
    atlas_scene(b->scene, atlas);
    b->gpu = std::make_unique<GpuScene>(b->scene);
    b->lights = std::make_unique<LightSet>(512);
    b->lights->update(*b->gpu, b->scene.lights);
    b->baker = std::make_unique<LightmapBaker>(*b->gpu, *b->lights, options);
    b->stats = b->baker->bake();
    b->lightmap = b->baker->read_lightmap();
    b->positions = read_texture(b->baker->tsg().position(), options.lightmap);
    return b;
}

// Mean lightmap RGB over texels whose surface point satisfies `where`.
template <class Predicate>
glm::dvec3 mean_irradiance(const BakedScene& b, Predicate where, std::size_t* count = nullptr) {
    glm::dvec3 sum(0.0);
    std::size_t n = 0;
    for (std::size_t i = 0; i < b.positions.rgba.size(); i += 4) {
        if (b.positions.rgba[i + 3] <= 0.0f) continue;
        const glm::vec3 p(b.positions.rgba[i], b.positions.rgba[i + 1], b.positions.rgba[i + 2]);
        if (!where(p)) continue;
        sum += glm::dvec3(b.lightmap.rgba[i], b.lightmap.rgba[i + 1], b.lightmap.rgba[i + 2]);
        ++n;
    }
    if (count) *count = n;
    return n ? sum / double(n) : sum;
}

// The light change of the server tests on builtin:cornell: its lamp moves to
// (0.4, 1.9, 0.3) (uploaded to `b`'s lights), watched by a camera at the
// front. Returns the new lights, for a fresh bake to compare with.
struct LampMove {
    CameraPose camera;
    std::vector<Light> lights;
};
inline LampMove move_cornell_lamp(BakedScene& b) {
    LampMove m{pose_looking_at(0.0, {0, 1, 3.9f}, {0, 1, 0}, glm::radians(39.3f), 1.33f), b.scene.lights};
    m.lights[0].position = glm::vec3(0.4f, 1.9f, 0.3f);
    b.lights->update(*b.gpu, m.lights);
    return m;
}

// A closed room seen from inside: the six faces of [lo, hi], facing inwards.
inline Mesh inward_box(const std::string& name, glm::vec3 lo, glm::vec3 hi, int material) {
    Mesh m = MeshBuilder(name, material).box(lo, hi, 0.0f, true).build();
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) std::swap(m.indices[t + 1], m.indices[t + 2]);
    for (glm::vec3& n : m.normals) n = -n;
    return m;
}

// `s` atlased at `resolution` texels.
inline Scene atlased(Scene s, int resolution) {
    AtlasOptions o;
    o.resolution = resolution;
    atlas_scene(s, o);
    return s;
}

// A closed box whose every wall emits `le` and reflects `rho`: the radiance
// is le / (1 - rho) everywhere, so is every texel's irradiance / pi (the
// furnace test). Atlased at 32^2.
inline Scene furnace_box(float rho, glm::vec3 le) {
    Scene scene;
    Material m;
    m.base_color = glm::vec4(glm::vec3(rho), 1.0f);
    m.emissive = le;
    scene.materials = {m};
    scene.meshes.push_back(inward_box("room", {-1, 0, -1}, {1, 2, 1}, 0));
    return atlased(scene, 32);
}

// A black box [-1,1] x [0,2] x [-1,1] whose +x wall alone emits (a quad just
// inside it, x = 0.99): from inside, the incident luminance is Le along the
// rays that leave through that wall and 0 along the others, so what paths
// estimate follows from a quadrature over directions (directional
// specular's gradient, the specular cap's truth). Atlased at 32^2.
inline Scene one_wall_lit_box(glm::vec3 le) {
    Scene scene;
    Material black;
    black.base_color = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    Material lamp = black;
    lamp.emissive = le;
    scene.materials = {black, lamp};
    scene.meshes.push_back(inward_box("room", {-1, 0, -1}, {1, 2, 1}, 0));
    scene.meshes.push_back(MeshBuilder("lamp", 1).quad({0.99f, 0, -1}, {0.99f, 0, 1}, {0.99f, 2, 1}, {0.99f, 2, -1}).build());
    return atlased(scene, 32);
}

// The path-traced reference of `scene` on the atlas bake_scene() gives it at
// options.lightmap (same texels as the bake).
inline ReferenceResult reference_for(Scene scene, const ReferenceOptions& options) {
    AtlasOptions atlas;
    atlas.resolution = options.lightmap;
    atlas_scene(scene, atlas);
    return trace_reference(scene, options);
}

inline std::size_t non_finite_values(const FloatImage& img) {
    std::size_t n = 0;
    for (float v : img.rgba) n += !std::isfinite(v);
    return n;
}

}  // namespace lc::test
