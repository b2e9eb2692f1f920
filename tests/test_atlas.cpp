// Lightmap atlas: pathological meshes, layout invariants checked independently
// of the engine's own statistics, density, determinism, uv1 reuse and errors.
#include "engine/atlas.h"
#include "engine/atlas_pack.h"

#include <catch2/catch.hpp>

#include <glm/glm.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

using namespace lc;

namespace {

// ------------------------------------------------------------ mesh helpers

void add_triangle(Mesh& m, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    m.indices.insert(m.indices.end(), {a, b, c});
}

std::uint32_t add_vertex(Mesh& m, glm::vec3 p, glm::vec3 n = glm::vec3(0, 0, 1)) {
    m.positions.push_back(p);
    m.normals.push_back(n);
    return static_cast<std::uint32_t>(m.positions.size() - 1);
}

// Flat quad o, o+u, o+u+v, o+v (counter-clockwise about u x v), own vertices.
void add_quad(Mesh& m, glm::vec3 o, glm::vec3 u, glm::vec3 v) {
    const glm::vec3 n = glm::normalize(glm::cross(u, v));
    const std::uint32_t a = add_vertex(m, o, n), b = add_vertex(m, o + u, n), c = add_vertex(m, o + u + v, n),
                        d = add_vertex(m, o + v, n);
    add_triangle(m, a, b, c);
    add_triangle(m, a, c, d);
}

// Box with 24 vertices (hard normals, as a loader delivers it), faces outward.
void add_box(Mesh& m, glm::vec3 lo, glm::vec3 hi) {
    const glm::vec3 s = hi - lo;
    add_quad(m, lo, {0, s.y, 0}, {s.x, 0, 0});                             // -z
    add_quad(m, {lo.x, lo.y, hi.z}, {s.x, 0, 0}, {0, s.y, 0});             // +z
    add_quad(m, lo, {0, 0, s.z}, {0, s.y, 0});                             // -x
    add_quad(m, {hi.x, lo.y, lo.z}, {0, s.y, 0}, {0, 0, s.z});             // +x
    add_quad(m, lo, {s.x, 0, 0}, {0, 0, s.z});                             // -y
    add_quad(m, {lo.x, hi.y, lo.z}, {0, 0, s.z}, {s.x, 0, 0});             // +y
}

Mesh box_mesh(const std::string& name, glm::vec3 lo, glm::vec3 hi) {
    Mesh m;
    m.name = name;
    add_box(m, lo, hi);
    return m;
}

// UV sphere with shared vertices: 2 * segments * (rings - 1) triangles.
Mesh sphere_mesh(const std::string& name, glm::vec3 centre, float radius, int rings, int segments) {
    Mesh m;
    m.name = name;
    const float pi = 3.14159265f;
    for (int r = 0; r <= rings; ++r)
        for (int s = 0; s <= segments; ++s) {
            const float theta = pi * r / rings, phi = 2.0f * pi * s / segments;
            const glm::vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
            add_vertex(m, centre + radius * n, n);
        }
    auto at = [&](int r, int s) { return static_cast<std::uint32_t>(r * (segments + 1) + s); };
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            if (r != 0) add_triangle(m, at(r, s), at(r, s + 1), at(r + 1, s));
            if (r != rings - 1) add_triangle(m, at(r, s + 1), at(r + 1, s + 1), at(r + 1, s));
        }
    return m;
}

// Wavy heightfield over [0, size]^2 in x/z, 2 * cells^2 triangles, facing +y.
Mesh heightfield_mesh(const std::string& name, int cells, float size, float amplitude) {
    Mesh m;
    m.name = name;
    for (int j = 0; j <= cells; ++j)
        for (int i = 0; i <= cells; ++i) {
            const float x = size * i / cells, z = size * j / cells;
            const float y = amplitude * std::sin(6.0f * x / size) * std::cos(5.0f * z / size);
            add_vertex(m, {x, y, z}, {0, 1, 0});
        }
    auto at = [&](int i, int j) { return static_cast<std::uint32_t>(j * (cells + 1) + i); };
    for (int j = 0; j < cells; ++j)
        for (int i = 0; i < cells; ++i) {
            add_triangle(m, at(i, j), at(i, j + 1), at(i + 1, j + 1));
            add_triangle(m, at(i, j), at(i + 1, j + 1), at(i + 1, j));
        }
    return m;
}

// Open cylinder along y with shared vertices.
Mesh cylinder_mesh(const std::string& name, glm::vec3 base, float radius, float height, int segments) {
    Mesh m;
    m.name = name;
    for (int s = 0; s <= segments; ++s) {
        const float phi = 6.2831853f * (s % segments) / segments;
        const glm::vec3 n(std::cos(phi), 0, std::sin(phi));
        add_vertex(m, base + radius * n, n);
        add_vertex(m, base + radius * n + glm::vec3(0, height, 0), n);
    }
    for (int s = 0; s < segments; ++s) {
        const std::uint32_t a = 2 * s, b = 2 * s + 1, c = 2 * s + 2, d = 2 * s + 3;
        add_triangle(m, a, b, d);
        add_triangle(m, a, d, c);
    }
    return m;
}

Scene scene_of(std::vector<Mesh> meshes) {
    Scene s;
    s.source = "test";
    s.meshes = std::move(meshes);
    s.materials.push_back(Material{});
    return s;
}

void scale_scene(Scene& scene, float factor) {
    for (Mesh& m : scene.meshes)
        for (glm::vec3& p : m.positions) p *= factor;
}

AtlasOptions options_at(int resolution, int padding = 2) {
    AtlasOptions o;
    o.resolution = resolution;
    o.padding = padding;
    return o;
}

// ------------------------------------------------------------ independent checks

double world_area(const Mesh& m, std::size_t t) {
    const glm::dvec3 a(m.positions[m.indices[3 * t]]), b(m.positions[m.indices[3 * t + 1]]),
        c(m.positions[m.indices[3 * t + 2]]);
    return 0.5 * glm::length(glm::cross(b - a, c - a));
}

bool is_degenerate(const Mesh& m, std::size_t t) {
    const glm::dvec3 a(m.positions[m.indices[3 * t]]), b(m.positions[m.indices[3 * t + 1]]),
        c(m.positions[m.indices[3 * t + 2]]);
    const double longest = std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
    return !(2.0 * world_area(m, t) > 1e-9 * longest * longest);
}

std::array<glm::dvec2, 3> texel_corners(const Mesh& m, std::size_t t, int n) {
    std::array<glm::dvec2, 3> p;
    for (int k = 0; k < 3; ++k) p[k] = glm::dvec2(m.uv1[m.indices[3 * t + k]]) * double(n);
    return p;
}

double uv_texel_area(const Mesh& m, std::size_t t, int n) {
    const auto p = texel_corners(m, t, n);
    return 0.5 * std::abs((p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[1].y - p[0].y) * (p[2].x - p[0].x));
}

double side(glm::dvec2 a, glm::dvec2 b, glm::dvec2 p) { return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x); }

bool segments_cross(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec2 d) {
    const double d1 = side(c, d, a), d2 = side(c, d, b), d3 = side(a, b, c), d4 = side(a, b, d);
    return ((d1 > 0) != (d2 > 0) || d1 == 0 || d2 == 0) && ((d3 > 0) != (d4 > 0) || d3 == 0 || d4 == 0) &&
           std::max(a.x, b.x) >= std::min(c.x, d.x) && std::max(c.x, d.x) >= std::min(a.x, b.x) &&
           std::max(a.y, b.y) >= std::min(c.y, d.y) && std::max(c.y, d.y) >= std::min(a.y, b.y);
}

bool point_in_triangle(const std::array<glm::dvec2, 3>& t, glm::dvec2 p) {
    const double s0 = side(t[0], t[1], p), s1 = side(t[1], t[2], p), s2 = side(t[2], t[0], p);
    return (s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0);
}

// Triangle / square overlap by containment and edge crossings (a different
// method from the engine's separating axes), squares shrunk by 1e-3 texel.
bool touches_texel(const std::array<glm::dvec2, 3>& t, int x, int y) {
    const double e = 1e-3;
    const glm::dvec2 lo(x + e, y + e), hi(x + 1 - e, y + 1 - e);
    for (const glm::dvec2& p : t)
        if (p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y) return true;
    const std::array<glm::dvec2, 4> sq{lo, glm::dvec2(hi.x, lo.y), hi, glm::dvec2(lo.x, hi.y)};
    for (const glm::dvec2& c : sq)
        if (point_in_triangle(t, c) && side(t[0], t[1], t[2]) != 0.0) return true;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 4; ++j)
            if (segments_cross(t[i], t[(i + 1) % 3], sq[j], sq[(j + 1) % 4])) return true;
    return false;
}

struct LayoutReport {
    bool uv_finite_in_unit_square = true;
    std::size_t shared_texels = 0;       // texels touched by two charts
    std::size_t close_pairs = 0;         // texel pairs of two charts nearer than the padding
    std::size_t uncovered_triangles = 0; // non-degenerate triangles touching no texel
    int charts = 0;
};

// Charts as the test sees them: triangles of one mesh joined through vertices
// with equal uv1 values (the engine gives charts disjoint uv1 regions).
std::vector<std::vector<int>> charts_by_shared_uv(const Scene& scene, int& count) {
    std::vector<std::vector<int>> chart(scene.meshes.size());
    count = 0;
    for (std::size_t mi = 0; mi < scene.meshes.size(); ++mi) {
        const Mesh& m = scene.meshes[mi];
        const std::size_t tris = m.triangle_count();
        std::vector<int> parent(tris);
        std::iota(parent.begin(), parent.end(), 0);
        auto find = [&](int x) {
            while (parent[x] != x) x = parent[x] = parent[parent[x]];
            return x;
        };
        std::map<std::pair<float, float>, int> first_triangle_at;
        for (std::size_t t = 0; t < tris; ++t)
            for (int k = 0; k < 3; ++k) {
                const glm::vec2 uv = m.uv1[m.indices[3 * t + k]];
                auto [it, inserted] = first_triangle_at.emplace(std::make_pair(uv.x, uv.y), int(t));
                if (!inserted) parent[find(int(t))] = find(it->second);
            }
        std::map<int, int> id;
        chart[mi].resize(tris);
        for (std::size_t t = 0; t < tris; ++t) {
            auto [it, inserted] = id.emplace(find(int(t)), count);
            if (inserted) ++count;
            chart[mi][t] = it->second;
        }
    }
    return chart;
}

LayoutReport check_layout(const Scene& scene, int n, int padding) {
    LayoutReport r;
    for (const Mesh& m : scene.meshes) {
        REQUIRE(m.uv1.size() == m.positions.size());
        for (const glm::vec2& uv : m.uv1)
            if (!std::isfinite(uv.x) || !std::isfinite(uv.y) || uv.x < 0 || uv.x > 1 || uv.y < 0 || uv.y > 1)
                r.uv_finite_in_unit_square = false;
    }
    const auto chart = charts_by_shared_uv(scene, r.charts);
    std::vector<int> owner(std::size_t(n) * n, -1);
    for (std::size_t mi = 0; mi < scene.meshes.size(); ++mi) {
        const Mesh& m = scene.meshes[mi];
        for (std::size_t t = 0; t < m.triangle_count(); ++t) {
            const auto p = texel_corners(m, t, n);
            const int x0 = std::max(0, int(std::floor(std::min({p[0].x, p[1].x, p[2].x}))));
            const int x1 = std::min(n - 1, int(std::floor(std::max({p[0].x, p[1].x, p[2].x}))));
            const int y0 = std::max(0, int(std::floor(std::min({p[0].y, p[1].y, p[2].y}))));
            const int y1 = std::min(n - 1, int(std::floor(std::max({p[0].y, p[1].y, p[2].y}))));
            bool any = false;
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x) {
                    if (!touches_texel(p, x, y)) continue;
                    any = true;
                    int& o = owner[std::size_t(y) * n + x];
                    if (o >= 0 && o != chart[mi][t]) ++r.shared_texels;
                    o = chart[mi][t];
                }
            if (!any && !is_degenerate(m, t)) ++r.uncovered_triangles;
        }
    }
    // Every other chart's texel must be more than `padding` texels away.
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const int o = owner[std::size_t(y) * n + x];
            if (o < 0) continue;
            for (int dy = -padding; dy <= padding; ++dy)
                for (int dx = -padding; dx <= padding; ++dx) {
                    const int px = x + dx, py = y + dy;
                    if (px < 0 || py < 0 || px >= n || py >= n) continue;
                    const int q = owner[std::size_t(py) * n + px];
                    if (q >= 0 && q != o) ++r.close_pairs;
                }
        }
    return r;
}

// Runs the atlas and every invariant the issue asks for.
AtlasStats atlas_and_check(Scene& scene, const AtlasOptions& options) {
    const std::size_t triangles_before = scene.triangle_count();
    const AtlasStats stats = atlas_scene(scene, options);
    CHECK(stats.generated);
    CHECK(scene.triangle_count() == triangles_before);
    CHECK(stats.triangles == triangles_before);
    CHECK(stats.overlapping_texels == 0);
    CHECK(stats.min_padding_texels >= options.padding);
    CHECK(stats.utilization > 0.0);
    CHECK(stats.utilization <= 1.0);
    const LayoutReport r = check_layout(scene, options.resolution, options.padding);
    CHECK(r.uv_finite_in_unit_square);
    CHECK(r.shared_texels == 0);
    CHECK(r.close_pairs == 0);
    CHECK(r.uncovered_triangles == 0);
    CHECK(r.charts == stats.charts);
    // The generated layout passes the reuse test itself: no texel centre twice.
    CHECK(uv1_is_valid(scene, options.resolution));
    for (const Mesh& m : scene.meshes) {
        CHECK(m.normals.size() == m.positions.size());
        for (std::uint32_t i : m.indices) REQUIRE(i < m.positions.size());
    }
    return stats;
}

std::vector<glm::vec2> all_uv1(const Scene& s) {
    std::vector<glm::vec2> uv;
    for (const Mesh& m : s.meshes) uv.insert(uv.end(), m.uv1.begin(), m.uv1.end());
    return uv;
}

bool bitwise_equal(const std::vector<glm::vec2>& a, const std::vector<glm::vec2>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (std::memcmp(&a[i], &b[i], sizeof(glm::vec2)) != 0) return false;
    return true;
}

// A mesh of `count` triangles sharing no vertex or edge.
Mesh separate_triangles(int count, float spacing) {
    Mesh m;
    m.name = "confetti";
    for (int i = 0; i < count; ++i) {
        const glm::vec3 o(spacing * (i % 100), 0, spacing * (i / 100));
        const std::uint32_t a = add_vertex(m, o), b = add_vertex(m, o + glm::vec3(0.5f, 0, 0)),
                            c = add_vertex(m, o + glm::vec3(0, 0, 0.5f));
        add_triangle(m, a, c, b);
    }
    return m;
}

}  // namespace

// ------------------------------------------------------------ basic layouts

TEST_CASE("atlas: a box gets one chart per face, packed without overlap", "[atlas]") {
    Scene scene = scene_of({box_mesh("box", {0, 0, 0}, {1, 2, 3})});
    AtlasOptions o = options_at(128);
    o.max_chart_extent = 1.0f;  // a lone box's faces are large next to the atlas
    const AtlasStats stats = atlas_and_check(scene, o);
    CHECK(stats.charts == 6);
    CHECK(stats.texels_per_meter > 0.0);
    // Faces do not share uv1 vertices: 6 faces x 4 corners.
    CHECK(scene.meshes[0].positions.size() == 24);
}

TEST_CASE("atlas: shared box vertices are split along chart boundaries", "[atlas]") {
    Mesh m;
    m.name = "welded box";
    for (int i = 0; i < 8; ++i) add_vertex(m, {float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1)});
    // Outward-facing quads over the 8 corners.
    const std::uint32_t faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 4, 6, 2},
                                       {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}};
    for (const auto& f : faces) {
        add_triangle(m, f[0], f[1], f[2]);
        add_triangle(m, f[0], f[2], f[3]);
    }
    Scene scene = scene_of({m});
    AtlasOptions o = options_at(64);
    o.max_chart_extent = 1.0f;
    const AtlasStats stats = atlas_and_check(scene, o);
    CHECK(stats.charts == 6);
    CHECK(scene.meshes[0].positions.size() == 24);  // each corner once per face
}

TEST_CASE("atlas: texel density is the same for every chart", "[atlas]") {
    Mesh m;
    m.name = "boxes";
    add_box(m, {0, 0, 0}, {1, 1, 1});
    add_box(m, {3, 0, 0}, {6, 0.5f, 2});
    add_box(m, {0, 0, 4}, {0.25f, 4, 4.25f});
    add_quad(m, {10, 0, 0}, glm::vec3(2, 1, 0.5f), glm::vec3(-1, 2, 0));  // tilted plane
    Scene scene = scene_of({m, box_mesh("other", {-5, 0, -5}, {-2, 3, -4})});
    const AtlasStats stats = atlas_and_check(scene, options_at(256));
    const double expected = stats.texels_per_meter * stats.texels_per_meter;
    for (const Mesh& mesh : scene.meshes)
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
            const double ratio = uv_texel_area(mesh, t, 256) / world_area(mesh, t);
            CHECK(ratio == Approx(expected).epsilon(1e-3));
        }
}

TEST_CASE("atlas: curved charts are never denser than the scene density", "[atlas]") {
    Scene scene = scene_of({sphere_mesh("ball", {0, 0, 0}, 1.0f, 24, 48)});
    const AtlasStats stats = atlas_and_check(scene, options_at(256));
    const double density2 = stats.texels_per_meter * stats.texels_per_meter;
    const double cos_twice_limit = std::cos(2.0 * 40.0 * 3.14159265 / 180.0);
    for (std::size_t t = 0; t < scene.meshes[0].triangle_count(); ++t) {
        const double ratio = uv_texel_area(scene.meshes[0], t, 256) / world_area(scene.meshes[0], t);
        CHECK(ratio <= density2 * 1.001);
        CHECK(ratio >= density2 * cos_twice_limit * 0.999);
    }
}

TEST_CASE("atlas: a 10 000-triangle curved surface", "[atlas]") {
    SECTION("sphere") {
        Scene scene = scene_of({sphere_mesh("sphere", {0, 0, 0}, 2.0f, 51, 100)});
        REQUIRE(scene.triangle_count() == 10000);
        const AtlasStats stats = atlas_and_check(scene, options_at(512));
        std::cout << "[atlas] sphere 10000 tris @512: " << stats.charts << " charts, utilisation "
                  << stats.utilization << ", " << stats.seconds << " s\n";
        CHECK(stats.utilization > 0.4);
    }
    SECTION("wavy heightfield") {
        Scene scene = scene_of({heightfield_mesh("waves", 71, 10.0f, 1.5f)});
        REQUIRE(scene.triangle_count() == 10082);
        const AtlasStats stats = atlas_and_check(scene, options_at(512));
        std::cout << "[atlas] heightfield 10082 tris @512: " << stats.charts << " charts, utilisation "
                  << stats.utilization << ", " << stats.seconds << " s\n";
        CHECK(stats.utilization > 0.5);
    }
}

TEST_CASE("atlas: long charts are split by max_chart_extent", "[atlas]") {
    Mesh m;
    m.name = "strip";
    for (int i = 0; i < 64; ++i) add_quad(m, {float(i), 0, 0}, {1, 0, 0}, {0, 0, -1});
    // Weld the strip into one surface.
    Mesh welded;
    welded.name = "strip";
    for (int i = 0; i <= 64; ++i) {
        add_vertex(welded, {float(i), 0, 0}, {0, 1, 0});
        add_vertex(welded, {float(i), 0, -1}, {0, 1, 0});
    }
    for (std::uint32_t i = 0; i < 64; ++i) {
        add_triangle(welded, 2 * i, 2 * i + 2, 2 * i + 3);
        add_triangle(welded, 2 * i, 2 * i + 3, 2 * i + 1);
    }
    Scene scene = scene_of({welded});
    AtlasOptions o = options_at(256);
    o.max_chart_extent = 0.25f;
    const AtlasStats stats = atlas_and_check(scene, o);
    CHECK(stats.charts > 1);
    Scene whole = scene_of({welded});
    o.max_chart_extent = 0.0f;  // no limit
    CHECK(atlas_and_check(whole, o).charts == 1);
}

TEST_CASE("atlas: a cylinder splits into charts by normal angle", "[atlas]") {
    Scene scene = scene_of({cylinder_mesh("pipe", {0, 0, 0}, 1.0f, 0.5f, 32)});
    const AtlasStats stats = atlas_and_check(scene, options_at(256));
    // 360 degrees at <= 40 degrees from a chart's normal: at least 5 charts.
    CHECK(stats.charts >= 5);
    CHECK(stats.charts <= 16);
}

TEST_CASE("atlas: a spiral ramp that would overlap itself is split", "[atlas]") {
    // Two turns of a shallow helicoid: every normal is close to +y, so one
    // chart could grow over both turns and its projection would fold.
    Mesh m;
    m.name = "ramp";
    const int steps = 160;
    for (int i = 0; i <= steps; ++i) {
        const float theta = 4.0f * 3.14159265f * i / steps;
        const glm::vec3 dir(std::cos(theta), 0.0f, std::sin(theta));
        const glm::vec3 up(0.0f, 0.05f * theta, 0.0f);
        add_vertex(m, up + 1.0f * dir, {0, 1, 0});
        add_vertex(m, up + 2.0f * dir, {0, 1, 0});
    }
    for (std::uint32_t i = 0; i < steps; ++i) {
        const std::uint32_t a = 2 * i, b = 2 * i + 1, c = 2 * i + 2, d = 2 * i + 3;
        add_triangle(m, a, c, d);
        add_triangle(m, a, d, b);
    }
    Scene scene = scene_of({m});
    AtlasOptions o = options_at(256);
    o.max_chart_extent = 0.0f;  // only the overlap check may split it
    const AtlasStats stats = atlas_and_check(scene, o);
    CHECK(stats.charts >= 2);
}

TEST_CASE("atlas: padding is held for odd, zero and wide paddings", "[atlas]") {
    for (int padding : {0, 1, 3, 6}) {
        INFO("padding " << padding);
        Scene scene = scene_of({box_mesh("a", {0, 0, 0}, {1, 2, 1}), sphere_mesh("b", {3, 1, 0}, 1.0f, 12, 24),
                                cylinder_mesh("c", {6, 0, 0}, 0.3f, 0.4f, 12), separate_triangles(40, 0.7f)});
        const AtlasStats stats = atlas_and_check(scene, options_at(256, padding));
        CHECK(stats.utilization > 0.25);
    }
}

// ------------------------------------------------------------ pathological meshes

TEST_CASE("atlas: pathological meshes", "[atlas]") {
    Mesh m = box_mesh("box", {0, 0, 0}, {1, 1, 1});
    SECTION("degenerate edge (a triangle repeats a vertex)") {
        add_triangle(m, 0, 0, 1);
    }
    SECTION("zero-area face (three collinear vertices)") {
        const std::uint32_t a = add_vertex(m, {2, 0, 0}), b = add_vertex(m, {3, 0, 0}), c = add_vertex(m, {4, 0, 0});
        add_triangle(m, a, b, c);
        add_triangle(m, 0, 1, 1);  // and one collapsed onto an existing edge
    }
    SECTION("zero-length edge (two vertices at one position)") {
        const std::uint32_t a = add_vertex(m, {0, 0, 0});  // same place as vertex 0
        add_triangle(m, 0, a, 1);
        const std::uint32_t p = add_vertex(m, {2, 2, 2}), q = add_vertex(m, {2, 2, 2}), r = add_vertex(m, {2, 2, 2});
        add_triangle(m, p, q, r);  // all three at one point
    }
    SECTION("duplicate face (same indices and a copy with its own vertices)") {
        add_triangle(m, m.indices[0], m.indices[1], m.indices[2]);
        const std::uint32_t a = add_vertex(m, m.positions[m.indices[3]]), b = add_vertex(m, m.positions[m.indices[4]]),
                            c = add_vertex(m, m.positions[m.indices[5]]);
        add_triangle(m, a, b, c);
    }
    SECTION("non-manifold fan (three faces on one edge)") {
        const std::uint32_t a = add_vertex(m, {0, 1, 0}), b = add_vertex(m, {0, 1, 1});
        const std::uint32_t c = add_vertex(m, {-1, 2, 0.5f}), d = add_vertex(m, {-1, 1, 0.5f});
        add_triangle(m, a, b, c);
        add_triangle(m, b, a, d);
    }
    SECTION("slivers (very thin long triangles)") {
        for (int i = 0; i < 20; ++i) {
            const float x = 2.0f + 0.1f * i;
            const std::uint32_t a = add_vertex(m, {x, 0, 0}), b = add_vertex(m, {x + 1e-4f, 0, 0}),
                                c = add_vertex(m, {x, 0, 3});
            add_triangle(m, a, c, b);
        }
        // A fan of slivers sharing edges.
        const std::uint32_t hub = add_vertex(m, {5, 0, 0});
        std::uint32_t prev = add_vertex(m, {5, 0, 5});
        for (int i = 1; i <= 30; ++i) {
            const std::uint32_t next = add_vertex(m, {5.0f + 1e-3f * i, 0, 5});
            add_triangle(m, hub, prev, next);
            prev = next;
        }
    }
    Scene scene = scene_of({m});
    const AtlasStats stats = atlas_and_check(scene, options_at(128));
    CHECK(stats.charts >= 6);
}

TEST_CASE("atlas: tiny and huge scene scales", "[atlas]") {
    for (float scale : {1e-3f, 1e4f}) {
        INFO("scale " << scale);
        Scene scene = scene_of({box_mesh("a", {0, 0, 0}, {1, 2, 1}), sphere_mesh("b", {3, 1, 0}, 1.0f, 12, 24)});
        scale_scene(scene, scale);
        const AtlasStats stats = atlas_and_check(scene, options_at(256));
        CHECK(stats.utilization > 0.3);
    }
    // The layout does not depend on the unit: densities scale inversely.
    Scene small = scene_of({box_mesh("a", {0, 0, 0}, {1, 2, 1})});
    Scene large = small;
    scale_scene(small, 1e-3f);
    scale_scene(large, 1e4f);
    const AtlasStats s = atlas_scene(small, options_at(128));
    const AtlasStats l = atlas_scene(large, options_at(128));
    CHECK(s.charts == l.charts);
    CHECK(s.texels_per_meter * 1e-3 == Approx(l.texels_per_meter * 1e4).epsilon(1e-3));
}

TEST_CASE("atlas: instanced meshes with identical positions get separate regions", "[atlas]") {
    const Mesh original = sphere_mesh("chair", {0, 0, 0}, 1.0f, 8, 16);
    Mesh copy = original;
    copy.name = "chair (instance 2)";
    Mesh mirrored = original;  // mirrored instance: x negated, winding flipped
    mirrored.name = "chair (mirrored)";
    for (glm::vec3& p : mirrored.positions) p.x = -p.x;
    for (std::size_t t = 0; t < mirrored.triangle_count(); ++t)
        std::swap(mirrored.indices[3 * t + 1], mirrored.indices[3 * t + 2]);
    Scene scene = scene_of({original, copy, mirrored});
    atlas_and_check(scene, options_at(256));
    // The two identical meshes do not share a texel: the layout check above
    // treats each mesh's charts separately; also their uv1 differ.
    CHECK_FALSE(bitwise_equal(scene.meshes[0].uv1, scene.meshes[1].uv1));
}

TEST_CASE("atlas: uv0 and normals follow the vertex split", "[atlas]") {
    Mesh m = box_mesh("box", {0, 0, 0}, {1, 1, 1});
    for (const glm::vec3& p : m.positions) m.uv0.emplace_back(p.x + 2 * p.y, p.z);
    const Mesh before = m;
    Scene scene = scene_of({m});
    atlas_and_check(scene, options_at(64));
    const Mesh& after = scene.meshes[0];
    REQUIRE(after.uv0.size() == after.positions.size());
    for (std::size_t c = 0; c < after.indices.size(); ++c) {
        CHECK(after.positions[after.indices[c]] == before.positions[before.indices[c]]);
        CHECK(after.normals[after.indices[c]] == before.normals[before.indices[c]]);
        CHECK(after.uv0[after.indices[c]] == before.uv0[before.indices[c]]);
    }
}

// ------------------------------------------------------------ determinism and reuse

TEST_CASE("atlas: two runs give bit-identical uv1", "[atlas]") {
    auto make = [] {
        return scene_of({box_mesh("a", {0, 0, 0}, {1, 2, 1}), sphere_mesh("b", {3, 1, 0}, 1.0f, 16, 32),
                         heightfield_mesh("c", 20, 5.0f, 1.0f)});
    };
    Scene first = make(), second = make();
    atlas_scene(first, options_at(256));
    atlas_scene(second, options_at(256));
    CHECK(bitwise_equal(all_uv1(first), all_uv1(second)));
    for (std::size_t i = 0; i < first.meshes.size(); ++i) CHECK(first.meshes[i].indices == second.meshes[i].indices);
}

TEST_CASE("atlas: a valid existing uv1 is kept", "[atlas]") {
    Mesh a, b;
    a.name = "a";
    b.name = "b";
    add_quad(a, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
    add_quad(b, {0, 0, 1}, {1, 0, 0}, {0, 1, 0});
    a.uv1 = {{0.1f, 0.1f}, {0.4f, 0.1f}, {0.4f, 0.4f}, {0.1f, 0.4f}};
    b.uv1 = {{0.5f, 0.5f}, {0.9f, 0.5f}, {0.9f, 0.9f}, {0.5f, 0.9f}};
    Scene scene = scene_of({a, b});
    REQUIRE(uv1_is_valid(scene, 64));
    const AtlasStats stats = atlas_scene(scene, options_at(64));
    CHECK_FALSE(stats.generated);
    CHECK(scene.meshes[0].uv1 == a.uv1);
    CHECK(scene.meshes[1].uv1 == b.uv1);
    CHECK(scene.meshes[0].indices == a.indices);
    CHECK(stats.charts == 2);
    CHECK(stats.overlapping_texels == 0);
    CHECK(stats.min_padding_texels == 5);  // capped at 2 * padding + 1
    // [6.4, 25.6] and [32, 57.6] texels square: 20 x 20 and 26 x 26 texels touched.
    CHECK(stats.utilization == Approx((20.0 * 20.0 + 26.0 * 26.0) / (64.0 * 64.0)));

    AtlasOptions regenerate = options_at(64);
    regenerate.keep_valid_uv1 = false;
    CHECK(atlas_scene(scene, regenerate).generated);
}

TEST_CASE("atlas: measure_atlas reports overlap and gaps of a given layout", "[atlas]") {
    Mesh a;
    a.name = "a";
    add_quad(a, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
    add_quad(a, {0, 0, 1}, {1, 0, 0}, {0, 1, 0});
    // Two charts 3 texels apart at 64 (x 0.1..0.4 and 0.4 + 3/64 + ...).
    const float gap = 4.0f / 64.0f;  // 4 texels between edges: 3 free texels when edges are on texel lines
    a.uv1 = {{0.125f, 0.125f}, {0.375f, 0.125f}, {0.375f, 0.375f}, {0.125f, 0.375f},
             {0.375f + gap, 0.125f}, {0.625f + gap, 0.125f}, {0.625f + gap, 0.375f}, {0.375f + gap, 0.375f}};
    Scene scene = scene_of({a});
    AtlasStats stats = measure_atlas(scene, 64, 2);
    CHECK(stats.charts == 2);
    CHECK(stats.overlapping_texels == 0);
    CHECK(stats.min_padding_texels == 4);
    CHECK(stats.utilization == Approx(2.0 * 16 * 16 / (64.0 * 64.0)));
    CHECK(stats.texels_per_meter == Approx(16.0));

    // Move the second chart onto the first: overlap, no gap.
    for (int i = 4; i < 8; ++i) scene.meshes[0].uv1[i].x -= 0.125f + gap;
    stats = measure_atlas(scene, 64, 2);
    CHECK(stats.overlapping_texels > 0);
    CHECK(stats.min_padding_texels == 0);
    CHECK_FALSE(uv1_is_valid(scene, 64));
}

TEST_CASE("atlas: an invalid existing uv1 is regenerated", "[atlas]") {
    Mesh a, b;
    a.name = "a";
    b.name = "b";
    add_quad(a, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
    add_quad(b, {0, 0, 1}, {1, 0, 0}, {0, 1, 0});
    SECTION("overlapping (both meshes on the same region)") {
        a.uv1 = {{0.1f, 0.1f}, {0.4f, 0.1f}, {0.4f, 0.4f}, {0.1f, 0.4f}};
        b.uv1 = a.uv1;
    }
    SECTION("outside [0,1]") {
        a.uv1 = {{0.1f, 0.1f}, {1.4f, 0.1f}, {1.4f, 0.4f}, {0.1f, 0.4f}};
        b.uv1 = {{0.5f, 0.5f}, {0.9f, 0.5f}, {0.9f, 0.9f}, {0.5f, 0.9f}};
    }
    SECTION("missing on one mesh") {
        a.uv1 = {{0.1f, 0.1f}, {0.4f, 0.1f}, {0.4f, 0.4f}, {0.1f, 0.4f}};
    }
    SECTION("folded (a triangle flipped onto its neighbour)") {
        a.uv1 = {{0.1f, 0.1f}, {0.4f, 0.1f}, {0.4f, 0.4f}, {0.4f, 0.12f}};
        b.uv1 = {{0.5f, 0.5f}, {0.9f, 0.5f}, {0.9f, 0.9f}, {0.5f, 0.9f}};
    }
    Scene scene = scene_of({a, b});
    CHECK_FALSE(uv1_is_valid(scene, 64));
    const AtlasStats stats = atlas_and_check(scene, options_at(64));
    CHECK(stats.generated);
}

TEST_CASE("atlas: both packers keep chart cores apart by the padding", "[atlas]") {
    using namespace lc::atlas_detail;
    std::vector<glm::dvec2> sizes;
    std::uint32_t seed = 12345;
    auto next = [&] { return (seed = seed * 1664525u + 1013904223u) / 4294967296.0; };
    for (int i = 0; i < 300; ++i) sizes.emplace_back(0.1 + 3.0 * next() * next(), 0.1 + 3.0 * next() * next());
    // Solid masks make the footprint packer's footprints its cores.
    const FootprintFn solid = [](std::size_t, double, int w, int h, std::vector<std::uint8_t>& cells) {
        cells.assign(std::size_t(w) * h, 1);
    };
    for (int padding : {0, 2, 3}) {
        for (bool by_footprint : {false, true}) {
            INFO("padding " << padding << (by_footprint ? ", footprint packer" : ", rectangle packer"));
            const PackedAtlas packed = pack_charts(sizes, by_footprint ? solid : FootprintFn{}, 256, padding, {});
            REQUIRE(packed.placements.size() == sizes.size());
            CHECK(packed.texels_per_meter > 0.0);
            struct Box { int x0, y0, x1, y1; };
            std::vector<Box> boxes;
            for (const Placement& p : packed.placements) {
                const int w = p.turns % 2 ? p.core_h : p.core_w, h = p.turns % 2 ? p.core_w : p.core_h;
                boxes.push_back({p.x, p.y, p.x + w, p.y + h});
                CHECK(p.x >= 0);
                CHECK(p.y >= 0);
                CHECK(p.x + w <= 256);
                CHECK(p.y + h <= 256);
            }
            std::size_t too_close = 0;
            for (std::size_t i = 0; i < boxes.size(); ++i)
                for (std::size_t j = i + 1; j < boxes.size(); ++j) {
                    const Box& a = boxes[i];
                    const Box& b = boxes[j];
                    const int gap_x = std::max(a.x0 - b.x1, b.x0 - a.x1), gap_y = std::max(a.y0 - b.y1, b.y0 - a.y1);
                    if (std::max(gap_x, gap_y) < padding) ++too_close;
                }
            CHECK(too_close == 0);
        }
    }
}

// ------------------------------------------------------------ errors and progress

TEST_CASE("atlas: impossible packing and bad options throw clear errors", "[atlas]") {
    Scene confetti = scene_of({separate_triangles(10000, 1.0f)});
    try {
        atlas_scene(confetti, options_at(16));
        FAIL("expected an exception");
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        CHECK(what.find("cannot pack") != std::string::npos);
        CHECK(what.find("10000 charts") != std::string::npos);
    }
    Scene box = scene_of({box_mesh("box", {0, 0, 0}, {1, 1, 1})});
    CHECK_THROWS_WITH(atlas_scene(box, options_at(4)), Catch::Contains("resolution"));
    CHECK_THROWS_WITH(atlas_scene(box, options_at(64, -1)), Catch::Contains("padding"));
    Mesh broken = box_mesh("broken", {0, 0, 0}, {1, 1, 1});
    broken.indices.push_back(999);
    broken.indices.push_back(0);
    broken.indices.push_back(1);
    Scene bad = scene_of({broken});
    CHECK_THROWS_WITH(atlas_scene(bad, options_at(64)), Catch::Contains("broken"));
}

TEST_CASE("atlas: many separate triangles still pack when they can", "[atlas]") {
    Scene confetti = scene_of({separate_triangles(2000, 1.0f)});
    const AtlasStats stats = atlas_and_check(confetti, options_at(256));
    CHECK(stats.charts == 2000);
}

TEST_CASE("atlas: progress reports charts, pack and measure stages", "[atlas]") {
    Scene scene = scene_of({box_mesh("box", {0, 0, 0}, {1, 1, 1}), sphere_mesh("s", {2, 0, 0}, 1, 8, 16)});
    AtlasOptions o = options_at(128);
    std::map<std::string, std::vector<float>> seen;
    o.progress = [&](const std::string& stage, float f) { seen[stage].push_back(f); };
    atlas_scene(scene, o);
    for (const char* stage : {"charts", "pack", "measure"}) {
        INFO(stage);
        REQUIRE(seen.count(stage) == 1);
        CHECK(seen[stage].back() == 1.0f);
        for (float f : seen[stage]) CHECK((f >= 0.0f && f <= 1.0f));
    }
}

// ------------------------------------------------------------ performance (hidden)

namespace {

// About 300k triangles: a grid of small boxes (furniture), large subdivided
// planes (floors, walls) and spheres (curved detail).
Scene big_procedural_scene() {
    std::vector<Mesh> meshes;
    for (int j = 0; j < 60; ++j)
        for (int i = 0; i < 200; ++i) {
            if (meshes.empty() || meshes.back().triangle_count() > 5000) {
                meshes.emplace_back();
                meshes.back().name = "boxes " + std::to_string(meshes.size());
            }
            const glm::vec3 lo(0.5f * i, 0.0f, 0.5f * j);
            add_box(meshes.back(), lo, lo + glm::vec3(0.2f + 0.001f * (i % 7), 0.3f, 0.15f + 0.002f * (j % 5)));
        }
    Mesh floor = heightfield_mesh("floor", 200, 100.0f, 0.0f);
    meshes.push_back(floor);
    Mesh wall = heightfield_mesh("wall", 100, 100.0f, 0.0f);
    for (glm::vec3& p : wall.positions) p = glm::vec3(p.x, p.z * 0.3f, -1.0f);
    meshes.push_back(wall);
    for (int s = 0; s < 10; ++s)
        meshes.push_back(sphere_mesh("sphere " + std::to_string(s), {10.0f * s, 3.0f, 40.0f}, 1.5f, 40, 80));
    return scene_of(std::move(meshes));
}

}  // namespace

TEST_CASE("atlas: performance on a 300k-triangle procedural scene", "[.atlas-perf]") {
    Scene scene = big_procedural_scene();
    AtlasOptions o = options_at(1024);
    const AtlasStats stats = atlas_scene(scene, o);
    std::cout << "[atlas-perf] " << scene.triangle_count() << " triangles @1024: " << stats.seconds << " s, "
              << stats.charts << " charts, utilisation " << stats.utilization << ", overlap "
              << stats.overlapping_texels << ", min padding " << stats.min_padding_texels << ", "
              << stats.texels_per_meter << " texels/m\n";
    CHECK(stats.overlapping_texels == 0);
    CHECK(stats.min_padding_texels >= o.padding);
}
