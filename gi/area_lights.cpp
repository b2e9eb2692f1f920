#include "gi/area_lights.h"

#include "engine/log.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <tuple>

namespace lc {
namespace {

float max_component(const glm::vec3& v) { return std::max(v.x, std::max(v.y, v.z)); }
float luminance(const glm::vec3& c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

struct DisjointSets {
    std::vector<std::size_t> parent;
    explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
    std::size_t find(std::size_t i) {
        while (parent[i] != i) i = parent[i] = parent[parent[i]];
        return i;
    }
    void join(std::size_t a, std::size_t b) { parent[find(a)] = find(b); }
};

struct EmissiveTriangle {
    glm::vec3 corner[3];
    glm::vec3 normal;   // unit, on the vertex normals' side (the front, as the reference tracer decides)
    float area;
};

// Connected (sharing a corner position) coplanar clusters of one mesh's triangles.
std::vector<std::vector<EmissiveTriangle>> coplanar_clusters(const std::vector<EmissiveTriangle>& tris, float eps) {
    DisjointSets sets(tris.size());
    std::map<std::tuple<long long, long long, long long>, std::vector<std::size_t>> by_corner;
    auto key = [&](const glm::vec3& p) {
        return std::make_tuple(std::llround(p.x / eps), std::llround(p.y / eps), std::llround(p.z / eps));
    };
    for (std::size_t t = 0; t < tris.size(); ++t)
        for (const glm::vec3& c : tris[t].corner) by_corner[key(c)].push_back(t);
    auto coplanar = [&](const EmissiveTriangle& a, const EmissiveTriangle& b) {
        if (glm::dot(a.normal, b.normal) < 0.999f) return false;
        for (const glm::vec3& c : b.corner)
            if (std::abs(glm::dot(a.normal, c - a.corner[0])) > 4.0f * eps) return false;
        return true;
    };
    for (const auto& [k, list] : by_corner)
        for (std::size_t i = 1; i < list.size(); ++i)
            for (std::size_t j = 0; j < i; ++j)
                if (sets.find(list[i]) != sets.find(list[j]) && coplanar(tris[list[i]], tris[list[j]]))
                    sets.join(list[i], list[j]);
    std::map<std::size_t, std::vector<EmissiveTriangle>> groups;
    for (std::size_t t = 0; t < tris.size(); ++t) groups[sets.find(t)].push_back(tris[t]);
    std::vector<std::vector<EmissiveTriangle>> out;
    for (auto& [root, g] : groups) out.push_back(std::move(g));
    return out;
}

AreaLight make_light(int material, const std::vector<EmissiveTriangle>& cluster, const glm::vec3& radiance, bool flip) {
    AreaLight l;
    l.material = material;
    l.radiance = radiance;
    glm::vec3 normal_sum(0.0f), centre_sum(0.0f);
    for (const EmissiveTriangle& t : cluster) {
        for (const glm::vec3& c : t.corner) l.triangles.push_back(c);
        normal_sum += t.normal * t.area;
        centre_sum += (t.corner[0] + t.corner[1] + t.corner[2]) * (t.area / 3.0f);
        l.area += t.area;
    }
    l.normal = glm::normalize(normal_sum) * (flip ? -1.0f : 1.0f);
    l.centre = centre_sum / l.area;
    return l;
}

}  // namespace

bool scene_has_emission(const Scene& scene) {
    for (const Mesh& m : scene.meshes)
        if (m.triangle_count() > 0 && m.material >= 0 && m.material < static_cast<int>(scene.materials.size()) &&
            max_component(scene.materials[m.material].emission()) > 0.0f)
            return true;
    return false;
}

AreaLightExtraction extract_area_lights(const Scene& scene, int max_lights) {
    AreaLightExtraction out;
    out.analytic_materials.assign(scene.materials.size(), 0);
    max_lights = std::clamp(max_lights, 0, kMaxAreaLights);
    const float eps = std::max(scene.bounds().radius(), 1e-6f) * 1e-5f;

    // Clusters per emissive material, each as one light per emitting side.
    struct Candidate {
        int material = 0;
        std::vector<AreaLight> lights;
        std::size_t triangles = 0;
        float power = 0.0f;   // luminance x area x sides: the order in which materials get the budget
    };
    std::map<int, Candidate> by_material;
    for (const Mesh& mesh : scene.meshes) {
        if (mesh.material < 0 || mesh.material >= static_cast<int>(scene.materials.size())) continue;
        const Material& mat = scene.materials[mesh.material];
        if (max_component(mat.emission()) <= 0.0f) continue;
        std::vector<EmissiveTriangle> tris;
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
            EmissiveTriangle e;
            glm::vec3 vn(0.0f);
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t i = mesh.indices[3 * t + k];
                e.corner[k] = mesh.positions[i];
                if (i < mesh.normals.size()) vn += mesh.normals[i];
            }
            const glm::vec3 c = glm::cross(e.corner[1] - e.corner[0], e.corner[2] - e.corner[0]);
            const float len = glm::length(c);
            if (!(len > 1e-20f)) continue;
            e.area = 0.5f * len;
            e.normal = c / len;
            if (glm::dot(e.normal, vn) < 0.0f) e.normal = -e.normal;
            tris.push_back(e);
        }
        Candidate& cand = by_material[mesh.material];
        cand.material = mesh.material;
        for (const auto& cluster : coplanar_clusters(tris, eps)) {
            cand.lights.push_back(make_light(mesh.material, cluster, mat.emission(), false));
            if (mat.double_sided) cand.lights.push_back(make_light(mesh.material, cluster, mat.emission(), true));
            cand.triangles += cluster.size() * (mat.double_sided ? 2 : 1);
            cand.power += luminance(mat.emission()) * cand.lights.back().area * (mat.double_sided ? 2.0f : 1.0f);
        }
    }
    out.emissive_materials = static_cast<int>(by_material.size());

    std::vector<Candidate*> order;
    for (auto& [m, c] : by_material) order.push_back(&c);
    std::stable_sort(order.begin(), order.end(), [](const Candidate* a, const Candidate* b) { return a->power > b->power; });
    std::size_t triangles = 0;
    for (Candidate* c : order) {
        if (c->lights.empty()) continue;   // only degenerate triangles: nothing to carry
        const bool fits = static_cast<int>(out.lights.size() + c->lights.size()) <= max_lights &&
                          triangles + c->triangles <= static_cast<std::size_t>(kMaxAreaLightTriangles);
        if (!fits) {
            ++out.skipped_materials;
            continue;
        }
        triangles += c->triangles;
        for (AreaLight& l : c->lights) out.lights.push_back(std::move(l));
        out.analytic_materials[c->material] = 1;
    }
    return out;
}

glm::vec3 polygon_irradiance(const std::vector<glm::vec3>& polygon, const glm::vec3& emitter_normal,
                             const glm::vec3& L, const glm::vec3& p, const glm::vec3& n) {
    if (polygon.size() < 3) return glm::vec3(0.0f);
    // Only the emitting side lights anything.
    if (glm::dot(emitter_normal, p - polygon[0]) <= 0.0f) return glm::vec3(0.0f);
    // Clip to the receiver's upper hemisphere (the formula integrates cos,
    // which turns negative below the horizon): Sutherland-Hodgman against
    // the tangent plane.
    std::vector<glm::vec3> clipped;
    for (std::size_t i = 0; i < polygon.size(); ++i) {
        const glm::vec3& a = polygon[i];
        const glm::vec3& b = polygon[(i + 1) % polygon.size()];
        const float da = glm::dot(n, a - p), db = glm::dot(n, b - p);
        if (da >= 0.0f) clipped.push_back(a);
        if ((da >= 0.0f) != (db >= 0.0f)) clipped.push_back(a + (b - a) * (da / (da - db)));
    }
    if (clipped.size() < 3) return glm::vec3(0.0f);
    double sum = 0.0;
    for (std::size_t i = 0; i < clipped.size(); ++i) {
        const glm::dvec3 a = glm::normalize(glm::dvec3(clipped[i] - p));
        const glm::dvec3 b = glm::normalize(glm::dvec3(clipped[(i + 1) % clipped.size()] - p));
        const glm::dvec3 c = glm::cross(a, b);
        const double s = glm::length(c);
        if (s <= 0.0) continue;
        // angle / |a x b| * dot(n, a x b), with the angle from atan2 (exact for small angles).
        sum += std::atan2(s, glm::dot(a, b)) / s * glm::dot(glm::dvec3(n), c);
    }
    return L * static_cast<float>(0.5 * std::abs(sum));
}

glm::vec3 area_light_irradiance(const AreaLight& light, const glm::vec3& p, const glm::vec3& n) {
    glm::vec3 e(0.0f);
    for (std::size_t t = 0; t + 2 < light.triangles.size(); t += 3)
        e += polygon_irradiance({light.triangles[t], light.triangles[t + 1], light.triangles[t + 2]}, light.normal,
                                light.radiance, p, n);
    return e;
}

}  // namespace lc
