// The reference path tracer: texel sample points (a CPU copy of the TSG's
// rules), an Embree scene with alpha-mask filters, and per-texel path tracing
// with next-event estimation. See reference_tracer.h and docs/reference.md.
#include "gi/reference_tracer.h"

#include "engine/atlas_raster.h"
#include "engine/log.h"
#include "gi/lightmap_error.h"
#include "gi/voxel_grid.h"

#include <embree3/rtcore.h>
#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <thread>

namespace lc {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

float luminance(glm::vec3 c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

// ---------------------------------------------------------------------------
// Texel sample points: the rules of shaders/tsg.frag, in double precision.

glm::dvec3 barycentric(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) {
    const glm::dvec2 v0 = b - a, v1 = c - a, v2 = p - a;
    const double d = v0.x * v1.y - v1.x * v0.y;
    const double v = (v2.x * v1.y - v1.x * v2.y) / d;
    const double w = (v0.x * v2.y - v2.x * v0.y) / d;
    return {1.0 - v - w, v, w};
}

glm::dvec2 closest_on_segment(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
    const glm::dvec2 ab = b - a;
    const double t = std::clamp(glm::dot(p - a, ab) / std::max(glm::dot(ab, ab), 1e-300), 0.0, 1.0);
    return a + t * ab;
}

// ---------------------------------------------------------------------------
// Materials and textures on the CPU.

float srgb_lut(std::uint8_t v) {
    static const std::array<float, 256> lut = [] {
        std::array<float, 256> t{};
        for (int i = 0; i < 256; ++i) t[i] = srgb_to_linear(i / 255.0f);
        return t;
    }();
    return lut[v];
}

// Bilinear, repeat wrap, like the GPU's sampler (mips aside: a path tracer
// averages over the footprint by itself). RGB decoded from sRGB, A linear.
glm::vec4 sample_image(const Image& img, glm::vec2 uv) {
    if (img.width <= 0 || img.height <= 0 || img.rgba.size() < std::size_t(img.width) * img.height * 4)
        return glm::vec4(1.0f);
    const float fx = uv.x * img.width - 0.5f, fy = uv.y * img.height - 0.5f;
    if (!std::isfinite(fx) || !std::isfinite(fy)) return glm::vec4(1.0f);
    const float x0f = std::floor(fx), y0f = std::floor(fy);
    const float tx = fx - x0f, ty = fy - y0f;
    auto wrap = [](long v, int n) { return static_cast<int>(((v % n) + n) % n); };
    const long x0 = static_cast<long>(std::fmod(x0f, float(img.width))), y0 = static_cast<long>(std::fmod(y0f, float(img.height)));
    glm::vec4 sum(0.0f);
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            const int x = wrap(x0 + i, img.width), y = wrap(y0 + j, img.height);
            const std::uint8_t* p = &img.rgba[(std::size_t(y) * img.width + x) * 4];
            const float w = (i ? tx : 1.0f - tx) * (j ? ty : 1.0f - ty);
            sum += w * glm::vec4(srgb_lut(p[0]), srgb_lut(p[1]), srgb_lut(p[2]), p[3] / 255.0f);
        }
    return sum;
}

struct MeshData {
    const Mesh* mesh = nullptr;
    const Material* material = nullptr;
    const Image* image = nullptr;          // base colour texture, when the mesh has uv0
    std::vector<glm::vec3> face_normal;    // unit, on the vertex normals' side (zero if degenerate)
    float alpha_cutoff = -1.0f;            // < 0: opaque

    glm::vec2 uv0(std::uint32_t tri, float u, float v) const {
        const std::uint32_t* i = &mesh->indices[3 * std::size_t(tri)];
        return (1.0f - u - v) * mesh->uv0[i[0]] + u * mesh->uv0[i[1]] + v * mesh->uv0[i[2]];
    }
    glm::vec4 base_color(std::uint32_t tri, float u, float v) const {
        glm::vec4 c = material->base_color;
        if (image) c *= sample_image(*image, uv0(tri, u, v));
        return c;
    }
};

// Alpha-masked surfaces let rays through where the base colour's alpha is
// below the cutoff (Blend counts as a mask at 0.5, as GpuScene does).
void alpha_filter(const RTCFilterFunctionNArguments* args) {
    const auto* data = static_cast<const MeshData*>(args->geometryUserPtr);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
        const float u = RTCHitN_u(args->hit, args->N, i), v = RTCHitN_v(args->hit, args->N, i);
        if (data->base_color(prim, u, v).a < data->alpha_cutoff) args->valid[i] = 0;
    }
}

// ---------------------------------------------------------------------------
// Punctual lights, as shaders/common/punctual_light.glsl evaluates them.

struct PunctualLight {
    LightType type;
    glm::vec3 position, direction;   // direction unit, the way the light travels
    glm::vec3 power;                 // colour * intensity
    float range, spot_scale, spot_offset;
};

PunctualLight prepare_light(const Light& l) {
    PunctualLight p;
    p.type = l.type;
    p.position = l.position;
    const float len = glm::length(l.direction);
    p.direction = len > 0.0f && std::isfinite(len) ? l.direction / len : glm::vec3(0.0f, -1.0f, 0.0f);
    p.power = l.color * l.intensity;
    p.range = l.range;
    // KHR_lights_punctual's smooth cone, the constants engine/light_set.cpp uploads.
    const float cos_outer = std::cos(l.outer_cone), cos_inner = std::cos(l.inner_cone);
    p.spot_scale = 1.0f / std::max(1e-3f, cos_inner - cos_outer);
    p.spot_offset = -cos_outer * p.spot_scale;
    return p;
}

struct LightSample {
    glm::vec3 l;            // unit, towards the light
    glm::vec3 irradiance;   // at normal incidence
    float distance;
};

LightSample sample_light(const PunctualLight& light, glm::vec3 p) {
    LightSample s;
    if (light.type == LightType::Directional) {
        s.l = -light.direction;
        s.irradiance = light.power;
        s.distance = kInf;
        return s;
    }
    const glm::vec3 to_light = light.position - p;
    const float d2 = std::max(glm::dot(to_light, to_light), 1e-12f);
    const float d = std::sqrt(d2);
    s.l = to_light / d;
    s.distance = d;
    float attenuation = 1.0f / d2;
    if (light.range > 0.0f) {
        const float r = d / light.range;
        attenuation *= std::clamp(1.0f - r * r * r * r, 0.0f, 1.0f);
    }
    if (light.type == LightType::Spot) {
        const float cd = glm::dot(light.direction, -s.l);
        const float spot = std::clamp(cd * light.spot_scale + light.spot_offset, 0.0f, 1.0f);
        attenuation *= spot * spot;
    }
    s.irradiance = light.power * attenuation;
    return s;
}

// ---------------------------------------------------------------------------
// Sampling.

// PCG32 (O'Neill): small, fast, and one independent stream per texel makes
// the result independent of the thread schedule.
struct Rng {
    std::uint64_t state = 0, inc = 1;
    Rng(std::uint64_t seed, std::uint64_t stream) {
        inc = (stream << 1u) | 1u;
        next();
        state += seed;
        next();
    }
    std::uint32_t next() {
        const std::uint64_t old = state;
        state = old * 6364136223846793005ULL + inc;
        const auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
        const auto rot = static_cast<std::uint32_t>(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
    }
    float uniform() { return (next() >> 8) * 0x1p-24f; }   // [0, 1)
};

std::uint64_t mix64(std::uint64_t x) {   // splitmix64's finaliser
    x += 0x9E3779B97F4A7C15ULL;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
    return x ^ (x >> 31);
}

// (x, y, z) in the tangent frame of unit n, in world space (Duff et al. 2017
// frame, as shaders/gi/cone_trace.glsl's lc_tangent_frame).
glm::vec3 around(glm::vec3 n, float x, float y, float z) {
    const float s = n.z >= 0.0f ? 1.0f : -1.0f;
    const float a = -1.0f / (s + n.z);
    const float b = n.x * n.y * a;
    const glm::vec3 t(1.0f + s * n.x * n.x * a, s * b, -s * n.x);
    const glm::vec3 bt(b, s + n.y * n.y * a, -n.y);
    return glm::normalize(x * t + y * bt + z * n);
}

// Cosine-weighted direction around unit n for a point (u1, u2) of the unit
// square.
glm::vec3 cosine_direction(glm::vec3 n, float u1, float u2) {
    const float r = std::sqrt(u1), phi = glm::two_pi<float>() * u2;
    return around(n, r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0f, 1.0f - u1)));
}

// A direction uniform over the solid angle of the cap around unit `axis`
// whose half-angle has cosine `cos_max`.
glm::vec3 cap_direction(glm::vec3 axis, float cos_max, float u1, float u2) {
    const float z = 1.0f - u1 * (1.0f - cos_max), r = std::sqrt(std::max(0.0f, 1.0f - z * z));
    const float phi = glm::two_pi<float>() * u2;
    return around(axis, r * std::cos(phi), r * std::sin(phi), z);
}

glm::vec3 cosine_direction(glm::vec3 n, Rng& rng) {
    const float u1 = rng.uniform(), u2 = rng.uniform();
    return cosine_direction(n, u1, u2);
}

// The power heuristic (Veach, beta = 2): the weight of the strategy with pdf
// `a` against the other one's `b`.
float power_heuristic(float a, float b) {
    const float a2 = a * a, b2 = b * b;
    return a2 + b2 > 0.0f ? a2 / (a2 + b2) : 0.0f;
}

// ---------------------------------------------------------------------------
// Embree.

struct DeviceDeleter {
    void operator()(RTCDevice d) const { rtcReleaseDevice(d); }
};
struct SceneDeleter {
    void operator()(RTCScene s) const { rtcReleaseScene(s); }
};
using DevicePtr = std::unique_ptr<RTCDeviceTy, DeviceDeleter>;
using ScenePtr = std::unique_ptr<RTCSceneTy, SceneDeleter>;

void embree_error(void*, RTCError code, const char* message) {
    log_error("embree error ", static_cast<int>(code), ": ", message ? message : "");
}

void check_device(RTCDevice device, const char* what) {
    const RTCError e = rtcGetDeviceError(device);
    if (e != RTC_ERROR_NONE) throw std::runtime_error(cat("reference tracer: Embree failed to ", what, " (error ", int(e), ")"));
}

class RayScene {
public:
    RayScene(const Scene& scene) {
        device_.reset(rtcNewDevice(nullptr));
        if (!device_) throw std::runtime_error("reference tracer: cannot create an Embree device");
        rtcSetDeviceErrorFunction(device_.get(), embree_error, nullptr);
        filters_ = rtcGetDeviceProperty(device_.get(), RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED) != 0;
        scene_.reset(rtcNewScene(device_.get()));
        rtcSetSceneFlags(scene_.get(), RTC_SCENE_FLAG_ROBUST);
        rtcSetSceneBuildQuality(scene_.get(), RTC_BUILD_QUALITY_HIGH);
        meshes_.resize(scene.meshes.size());
        bool warned = false;
        for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
            const Mesh& mesh = scene.meshes[m];
            MeshData& d = meshes_[m];
            d.mesh = &mesh;
            if (mesh.material < 0 || std::size_t(mesh.material) >= scene.materials.size())
                throw std::runtime_error(cat("reference tracer: mesh ", m, " ('", mesh.name, "') has no material ", mesh.material));
            d.material = &scene.materials[mesh.material];
            const int img = d.material->base_color_image;
            if (img >= 0 && std::size_t(img) < scene.images.size() && mesh.uv0.size() == mesh.positions.size())
                d.image = &scene.images[img];
            if (d.material->alpha_mode != AlphaMode::Opaque)
                d.alpha_cutoff = d.material->alpha_mode == AlphaMode::Mask ? d.material->alpha_cutoff : 0.5f;
            d.face_normal.resize(mesh.triangle_count());
            for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
                const glm::vec3 a = mesh.positions[mesh.indices[3 * t]], b = mesh.positions[mesh.indices[3 * t + 1]],
                                c = mesh.positions[mesh.indices[3 * t + 2]];
                glm::vec3 n = glm::cross(b - a, c - a);
                const float len = glm::length(n);
                n = len > 0.0f && std::isfinite(len) ? n / len : glm::vec3(0.0f);
                // The outside is where the vertex normals point (what the TSG
                // and the renderer use), even where the winding disagrees.
                glm::vec3 vn = n;
                if (mesh.normals.size() == mesh.positions.size())
                    vn = mesh.normals[mesh.indices[3 * t]] + mesh.normals[mesh.indices[3 * t + 1]] +
                         mesh.normals[mesh.indices[3 * t + 2]];
                d.face_normal[t] = glm::dot(n, vn) < 0.0f ? -n : n;
            }
            // Every mesh gets a geometry (possibly empty) so geomID == mesh index.
            RTCGeometry g = rtcNewGeometry(device_.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
            auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                                  3 * sizeof(float), std::max<std::size_t>(mesh.positions.size(), 1)));
            auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                      3 * sizeof(unsigned), mesh.triangle_count()));
            check_device(device_.get(), "allocate geometry buffers");
            for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
                v[3 * i] = mesh.positions[i].x;
                v[3 * i + 1] = mesh.positions[i].y;
                v[3 * i + 2] = mesh.positions[i].z;
            }
            if (mesh.positions.empty()) v[0] = v[1] = v[2] = 0.0f;
            for (std::size_t i = 0; i < mesh.triangle_count() * 3; ++i) {
                if (mesh.indices[i] >= mesh.positions.size())
                    throw std::runtime_error(cat("reference tracer: mesh ", m, " ('", mesh.name, "') index ", mesh.indices[i],
                                                 " out of range"));
                ix[i] = mesh.indices[i];
            }
            if (d.alpha_cutoff >= 0.0f) {
                if (filters_) {
                    rtcSetGeometryUserData(g, &d);
                    rtcSetGeometryIntersectFilterFunction(g, alpha_filter);
                    rtcSetGeometryOccludedFilterFunction(g, alpha_filter);
                } else if (!warned) {
                    log_warn("reference tracer: this Embree has no filter functions; alpha masks are treated as opaque");
                    warned = true;
                }
            }
            rtcCommitGeometry(g);
            rtcAttachGeometryByID(scene_.get(), g, static_cast<unsigned>(m));
            rtcReleaseGeometry(g);
        }
        rtcCommitScene(scene_.get());
        check_device(device_.get(), "build the scene");
    }

    RTCScene get() const { return scene_.get(); }
    const MeshData& mesh(unsigned id) const { return meshes_[id]; }

private:
    DevicePtr device_;
    ScenePtr scene_;
    std::vector<MeshData> meshes_;
    bool filters_ = false;
};

// ---------------------------------------------------------------------------
// Emissive triangles, for next-event estimation.

struct EmissiveTriangle {
    unsigned mesh = 0;
    std::uint32_t triangle = 0;
    glm::vec3 a{0.0f}, ab{0.0f}, ac{0.0f};   // vertex and edges
    glm::vec3 normal{0.0f};                   // the emitting (front) side
    glm::vec3 radiance{0.0f};
    bool double_sided = false;
};

// Triangles chosen with probability proportional to their power (emitted
// luminance x area, both sides for double-sided materials), a uniform point
// on the chosen one.
class EmitterSet {
public:
    EmitterSet(const Scene& scene, const RayScene& rays) {
        area_pdf_.resize(scene.meshes.size());
        std::vector<double> power;
        for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
            const MeshData& d = rays.mesh(static_cast<unsigned>(m));
            const glm::vec3 le = d.material->emission();
            if (!(luminance(le) > 0.0f) || !std::isfinite(luminance(le))) continue;
            area_pdf_[m].assign(d.mesh->triangle_count(), 0.0f);
            for (std::size_t t = 0; t < d.mesh->triangle_count(); ++t) {
                const std::uint32_t* ix = &d.mesh->indices[3 * t];
                EmissiveTriangle e;
                e.mesh = static_cast<unsigned>(m);
                e.triangle = static_cast<std::uint32_t>(t);
                e.a = d.mesh->positions[ix[0]];
                e.ab = d.mesh->positions[ix[1]] - e.a;
                e.ac = d.mesh->positions[ix[2]] - e.a;
                const float area = 0.5f * glm::length(glm::cross(e.ab, e.ac));
                if (!(area > 0.0f) || !std::isfinite(area) || d.face_normal[t] == glm::vec3(0.0f)) continue;
                e.normal = d.face_normal[t];
                e.radiance = le;
                e.double_sided = d.material->double_sided;
                triangles_.push_back(e);
                area_.push_back(area);
                power.push_back(double(luminance(le)) * area * (e.double_sided ? 2.0 : 1.0));
            }
        }
        double total = 0.0;
        for (double p : power) cdf_.push_back(total += p);
        for (std::size_t i = 0; i < triangles_.size(); ++i) {
            const double select = power[i] / total;
            select_pdf_.push_back(static_cast<float>(select));
            area_pdf_[triangles_[i].mesh][triangles_[i].triangle] = static_cast<float>(select / area_[i]);
        }
    }

    bool empty() const { return triangles_.empty(); }
    std::size_t size() const { return triangles_.size(); }

    // Index of the triangle whose power interval holds u in [0, 1).
    std::size_t pick(float u) const {
        const double target = double(u) * cdf_.back();
        const auto it = std::upper_bound(cdf_.begin(), cdf_.end(), target);
        return std::min<std::size_t>(std::size_t(it - cdf_.begin()), triangles_.size() - 1);
    }
    const EmissiveTriangle& triangle(std::size_t i) const { return triangles_[i]; }
    float area_pdf(std::size_t i) const { return select_pdf_[i] / area_[i]; }
    // Probability density per unit area of light-sampling a point of this
    // triangle (0 for a triangle that is not sampled).
    float area_pdf(unsigned mesh, std::uint32_t triangle) const {
        const std::vector<float>& pdf = area_pdf_[mesh];
        return triangle < pdf.size() ? pdf[triangle] : 0.0f;
    }

private:
    std::vector<EmissiveTriangle> triangles_;
    std::vector<float> area_, select_pdf_;
    std::vector<double> cdf_;
    std::vector<std::vector<float>> area_pdf_;   // [mesh][triangle]
};

// ---------------------------------------------------------------------------
// Paths.

struct PathResult {
    glm::vec3 radiance{0.0f};
    // The part of `radiance` from next-event estimation at the path's origin
    // and the direction it came from; the rest came along the first direction.
    glm::vec3 origin_emission{0.0f};
    glm::vec3 origin_emission_dir{0.0f};
    bool first_hit_back = false;
    std::size_t rays = 0;
};

class PathTracer {
public:
    PathTracer(const RayScene& rays, const EmitterSet& emitters, const std::vector<PunctualLight>& lights,
               const ReferenceOptions& o, float epsilon)
        : rays_(rays), emitters_(emitters), lights_(lights), options_(o), eps_(epsilon) {
        rtcInitIntersectContext(&ctx_);
    }

    // Radiance arriving at `origin` (a surface point with unit normal
    // `normal`, already moved off it), cosine-weighted over its hemisphere,
    // along first direction `dir`, from surfaces only (the punctual lights
    // reach it only through what they light). `Along::Direction`: the
    // radiance arriving along `dir` alone (no next-event estimate at the
    // origin, so emission found by `dir` counts in full).
    enum class Along { Hemisphere, Direction };
    PathResult trace(glm::vec3 origin, glm::vec3 normal, glm::vec3 dir, Rng& rng, Along along = Along::Hemisphere) {
        PathResult r;
        glm::vec3 throughput(1.0f);
        if (along == Along::Hemisphere) {
            r.origin_emission = emitter_sample(origin, normal, rng, r.rays, &r.origin_emission_dir);
            r.radiance += r.origin_emission;
        }
        for (int bounce = 1; bounce <= options_.max_bounces; ++bounce) {
            RTCRayHit rh;
            set_ray(rh.ray, origin, dir, kInf);
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(rays_.get(), &ctx_, &rh);
            ++r.rays;
            if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) break;   // no environment light
            const MeshData& m = rays_.mesh(rh.hit.geomID);
            const std::uint32_t tri = rh.hit.primID;
            const float u = rh.hit.u, v = rh.hit.v;
            glm::vec3 ng = m.face_normal[tri];
            if (ng == glm::vec3(0.0f)) break;   // cannot happen for a hit; be safe
            const bool front = glm::dot(dir, ng) < 0.0f;
            if (bounce == 1) r.first_hit_back = !front;
            if (!front) ng = -ng;   // a wall's back side reflects like its front
            if (front || m.material->double_sided)
                r.radiance += throughput * m.material->emission() *
                              (bounce == 1 && along == Along::Direction
                                   ? 1.0f
                                   : hit_weight(rh.hit.geomID, tri, normal, dir, ng, rh.ray.tfar));

            const std::uint32_t* ix = &m.mesh->indices[3 * std::size_t(tri)];
            const glm::vec3 p = (1.0f - u - v) * m.mesh->positions[ix[0]] + u * m.mesh->positions[ix[1]] +
                                v * m.mesh->positions[ix[2]];
            const glm::vec3 albedo = glm::vec3(m.base_color(tri, u, v)) * (1.0f - m.material->metallic);
            const glm::vec3 q = p + ng * eps_;
            if (albedo == glm::vec3(0.0f)) break;   // nothing reflected, nothing more to add
            r.radiance += throughput * albedo * punctual_light(q, ng, r.rays);
            // Emission reached from here is one more surface hit.
            if (bounce < options_.max_bounces) r.radiance += throughput * albedo * emitter_sample(q, ng, rng, r.rays);
            // Continue: cosine sampling cancels cos / pi, leaving the albedo.
            throughput *= albedo;
            if (bounce >= options_.roulette_from) {
                const float keep = std::min(std::max({throughput.r, throughput.g, throughput.b}), 0.95f);
                if (!(keep > 0.0f) || rng.uniform() >= keep) break;
                throughput /= keep;
            }
            origin = q;
            normal = ng;
            dir = cosine_direction(ng, rng);
        }
        return r;
    }

    // Distance from `origin` along `dir` to the first surface, kInf when the
    // ray leaves the scene (alpha masks let rays through).
    float first_hit(glm::vec3 origin, glm::vec3 dir) {
        RTCRayHit rh;
        set_ray(rh.ray, origin, dir, kInf);
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(rays_.get(), &ctx_, &rh);
        return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? kInf : rh.ray.tfar;
    }

private:
    // Lambertian reflection of each punctual light at q / albedo, i.e. the
    // irradiance / pi it gets from them.
    glm::vec3 punctual_light(glm::vec3 q, glm::vec3 ng, std::size_t& rays) {
        glm::vec3 sum(0.0f);
        for (const PunctualLight& light : lights_) {
            const LightSample s = sample_light(light, q);
            const float c = glm::dot(ng, s.l);
            if (c <= 0.0f || luminance(s.irradiance) <= 0.0f) continue;
            if (visible(q, s.l, std::isinf(s.distance) ? kInf : s.distance, rays))
                sum += glm::one_over_pi<float>() * s.irradiance * c;
        }
        return sum;
    }

    // Next-event estimation of the emitted radiance arriving at x, cosine-
    // weighted (an estimate of the emitters' part of E / pi), MIS-weighted
    // against the cosine-sampled direction finding the same point.
    glm::vec3 emitter_sample(glm::vec3 x, glm::vec3 n, Rng& rng, std::size_t& rays, glm::vec3* dir = nullptr) {
        if (emitters_.empty()) return glm::vec3(0.0f);
        const std::size_t k = emitters_.pick(rng.uniform());
        const EmissiveTriangle& e = emitters_.triangle(k);
        // A uniform point: (u, v) as Embree's barycentrics.
        const float su = std::sqrt(rng.uniform()), w = rng.uniform();
        const float u = su * (1.0f - w), v = su * w;
        const glm::vec3 y = e.a + u * e.ab + v * e.ac;
        const glm::vec3 to = y - x;
        const float d2 = glm::dot(to, to);
        if (!(d2 > 0.0f)) return glm::vec3(0.0f);
        const float d = std::sqrt(d2);
        const glm::vec3 l = to / d;
        const float cos_x = glm::dot(n, l);
        float cos_y = -glm::dot(e.normal, l);
        if (cos_x <= 0.0f || (cos_y <= 0.0f && !e.double_sided)) return glm::vec3(0.0f);
        cos_y = std::abs(cos_y);
        if (!(cos_y > 1e-7f)) return glm::vec3(0.0f);
        const MeshData& m = rays_.mesh(e.mesh);
        if (m.alpha_cutoff >= 0.0f && m.base_color(e.triangle, u, v).a < m.alpha_cutoff) return glm::vec3(0.0f);   // a hole
        const float pdf_light = emitters_.area_pdf(k) * d2 / cos_y;
        const float pdf_cosine = cos_x * glm::one_over_pi<float>();
        if (!(pdf_light > 0.0f) || !std::isfinite(pdf_light) || !visible(x, l, d, rays)) return glm::vec3(0.0f);
        if (dir) *dir = l;
        return e.radiance * (pdf_cosine / pdf_light * power_heuristic(pdf_light, pdf_cosine));
    }

    // The MIS weight of emission found by the cosine-sampled direction `dir`
    // from a point with normal `n`, hitting triangle (mesh, tri) with
    // oriented normal ng at distance t.
    float hit_weight(unsigned mesh, std::uint32_t tri, glm::vec3 n, glm::vec3 dir, glm::vec3 ng, float t) const {
        const float area_pdf = emitters_.area_pdf(mesh, tri);
        if (area_pdf == 0.0f) return 1.0f;
        const float cos_y = std::abs(glm::dot(dir, ng));
        const float pdf_light = cos_y > 0.0f ? area_pdf * t * t / cos_y : kInf;
        const float pdf_cosine = std::max(glm::dot(n, dir), 0.0f) * glm::one_over_pi<float>();
        if (!std::isfinite(pdf_light)) return 0.0f;   // grazing: light sampling would have found it, never
        return power_heuristic(pdf_cosine, pdf_light);
    }

    // An occlusion ray from q towards l, stopping short of `distance`.
    bool visible(glm::vec3 q, glm::vec3 l, float distance, std::size_t& rays) {
        RTCRay shadow;
        set_ray(shadow, q, l, std::isinf(distance) ? kInf : distance * (1.0f - 1e-5f) - eps_);
        if (!(shadow.tfar > 0.0f)) return false;
        rtcOccluded1(rays_.get(), &ctx_, &shadow);
        ++rays;
        return shadow.tfar >= 0.0f;
    }

    static void set_ray(RTCRay& ray, glm::vec3 o, glm::vec3 d, float tfar) {
        ray.org_x = o.x; ray.org_y = o.y; ray.org_z = o.z;
        ray.dir_x = d.x; ray.dir_y = d.y; ray.dir_z = d.z;
        ray.tnear = 0.0f;
        ray.tfar = tfar;
        ray.time = 0.0f;
        ray.mask = 0xFFFFFFFFu;
        ray.id = 0;
        ray.flags = 0;
    }

    const RayScene& rays_;
    const EmitterSet& emitters_;
    const std::vector<PunctualLight>& lights_;
    const ReferenceOptions& options_;
    float eps_;
    RTCIntersectContext ctx_;
};

// Where a texel's paths start: its surface point moved off the surface along
// the normal and, by twice that, towards the triangle's centroid. The second
// part matters for edge texels, whose point lies on the triangle's edge:
// there, in a corner, the point is also on the neighbouring wall's plane and
// half the rays would slip through it or hit its back.
glm::vec3 sample_origin_impl(const Scene& scene, const ReferenceTexel& t, float eps) {
    const Mesh& mesh = scene.meshes[t.mesh];
    const std::uint32_t* ix = &mesh.indices[3 * std::size_t(t.triangle)];
    const glm::vec3 centroid = (mesh.positions[ix[0]] + mesh.positions[ix[1]] + mesh.positions[ix[2]]) / 3.0f;
    const glm::vec3 to_centre = centroid - t.position;
    const float d = glm::length(to_centre);
    glm::vec3 p = t.position;
    if (d > 0.0f && std::isfinite(d)) p += to_centre * (std::min(2.0f * eps, 0.5f * d) / d);
    return p + t.normal * eps;
}

// Ray origins move off the surface by a scene-relative epsilon: enough float
// ulps at the scene's largest coordinates, far below any feature.
float ray_epsilon_impl(const Scene& scene) {
    const Bounds b = scene.bounds();
    const float extent = std::max({glm::length(b.extent()), std::abs(b.min.x), std::abs(b.min.y), std::abs(b.min.z),
                                   std::abs(b.max.x), std::abs(b.max.y), std::abs(b.max.z)});
    return std::max(5e-5f * extent, 1e-30f);
}

// Paths per batch: a k x k jittered grid of first directions (stratified:
// a finer grid never adds variance), k as large as leaves at least 8
// batches in the minimum count (fewer make the error bar itself too noisy:
// with 4, 7 % of texels were off by more than 3 SE), at most 4.
int batch_size(int spp) {
    const int k = std::clamp(static_cast<int>(std::sqrt(spp / 8.0)), 1, 4);
    return k * k;
}

// One texel's samples so far. The estimate is the mean of the batch means
// (equal batch sizes), its standard error their spread: batches are
// independent, paths within a batch are not (stratified).
struct TexelSamples {
    Rng rng{0, 0};
    glm::dvec3 sum{0.0};         // RGB over finite paths
    std::size_t finite = 0, paths = 0, back = 0, rays = 0, dropped = 0;
    int batches = 0;
    double batch_mean_y = 0.0, batch_m2 = 0.0;   // Welford over batch mean luminances

    glm::vec3 mean() const { return finite ? glm::vec3(sum / double(finite)) : glm::vec3(0.0f); }
    double luminance_mean() const { return batch_mean_y; }
    double std_error() const { return batches > 1 ? std::sqrt(batch_m2 / (batches - 1) / batches) : 0.0; }
    // Most first hits on back faces: the point lies inside or behind geometry
    // (a floor under a block), which the client never sees; the cone tracer's
    // "buried" flag leaves such texels to dilation.
    bool buried() const { return 2 * back > paths; }
};

struct TexelJob {
    const ReferenceTexel* texel;
    glm::vec3 origin;
};

void add_batch(PathTracer& tracer, const TexelJob& job, int strata_per_axis, TexelSamples& s) {
    glm::dvec3 batch(0.0);
    std::size_t finite = 0;
    for (int i = 0; i < strata_per_axis; ++i)
        for (int j = 0; j < strata_per_axis; ++j) {
            const float u1 = (i + s.rng.uniform()) / strata_per_axis, u2 = (j + s.rng.uniform()) / strata_per_axis;
            const PathResult r = tracer.trace(job.origin, job.texel->normal,
                                              cosine_direction(job.texel->normal, u1, u2), s.rng);
            s.rays += r.rays;
            s.back += r.first_hit_back;
            ++s.paths;
            const glm::vec3 L = r.radiance;
            if (!std::isfinite(L.r) || !std::isfinite(L.g) || !std::isfinite(L.b)) {
                ++s.dropped;
                continue;
            }
            batch += glm::dvec3(L);
            ++finite;
        }
    s.sum += batch;
    s.finite += finite;
    const glm::dvec3 m = finite ? batch / double(finite) : glm::dvec3(0.0);
    const double y = 0.2126 * m.r + 0.7152 * m.g + 0.0722 * m.b;
    ++s.batches;
    const double delta = y - s.batch_mean_y;
    s.batch_mean_y += delta / s.batches;
    s.batch_m2 += delta * (y - s.batch_mean_y);
}

// Runs fn(state, i) for i in [0, count) on `threads` workers, each with its
// own state from make_state(), handing out chunks of `chunk` from an atomic
// counter; reports the fraction done to `progress` from the calling thread.
template <class MakeState, class Fn>
void parallel_for(std::size_t count, std::size_t chunk, int threads, const std::string& stage,
                  const std::function<void(const std::string&, float)>& progress, MakeState make_state, Fn fn) {
    std::atomic<std::size_t> next{0}, done{0};
    auto worker = [&] {
        auto state = make_state();
        for (std::size_t begin; (begin = next.fetch_add(chunk)) < count;) {
            const std::size_t end = std::min(count, begin + chunk);
            for (std::size_t i = begin; i < end; ++i) fn(state, i);
            done += end - begin;
        }
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    if (progress) {
        while (done.load() < count) {
            progress(stage, float(done.load()) / float(std::max<std::size_t>(count, 1)));
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
    }
    for (std::thread& t : pool) t.join();
    if (progress) progress(stage, 1.0f);
}

int thread_count(int requested) {
    const int threads = requested > 0 ? requested : static_cast<int>(std::thread::hardware_concurrency());
    return std::max(1, threads);
}

// A fixed set of cosine-distributed directions (a Fibonacci lattice on the
// unit square) for the exterior test: the same for every texel.
constexpr int kEscapeRays = 32;

// `enclosure`: one voxel of the default grid, the distance cones skip.
std::uint8_t surface_class(PathTracer& tracer, const ReferenceTexel& t, glm::vec3 origin, float enclosure) {
    const std::uint8_t orientation = t.normal.y > 0.7f ? kSurfaceUp : t.normal.y < -0.7f ? kSurfaceDown : kSurfaceVertical;
    int escaped = 0, near = 0;
    for (int i = 0; i < kEscapeRays; ++i) {
        const float u1 = (i + 0.5f) / kEscapeRays, u2 = std::fmod(i * 0.6180339887f, 1.0f);
        const float hit = tracer.first_hit(origin, cosine_direction(t.normal, u1, u2));
        escaped += hit == kInf;
        near += hit < enclosure;
    }
    return orientation | (2 * escaped > kEscapeRays ? kSurfaceExterior : kSurfaceInterior) |
           (2 * near > kEscapeRays ? kSurfaceEnclosed : kSurfaceNotEnclosed);
}

std::vector<std::uint8_t> classify_texels(const Scene& scene, const std::vector<TexelJob>& jobs, int resolution, int threads,
                                          const std::function<PathTracer()>& make_tracer) {
    std::vector<std::uint8_t> classes(std::size_t(resolution) * resolution, 0);
    const float enclosure = fit_voxel_grid(scene.bounds(), VoxelGrid{}.resolution).voxel_size();
    parallel_for(jobs.size(), 256, threads, "classes", nullptr, make_tracer, [&](PathTracer& tracer, std::size_t i) {
        const ReferenceTexel& t = *jobs[i].texel;
        classes[std::size_t(t.y) * resolution + t.x] = surface_class(tracer, t, jobs[i].origin, enclosure);
    });
    return classes;
}

}  // namespace

float reference_ray_epsilon(const Scene& scene) { return ray_epsilon_impl(scene); }
glm::vec3 reference_path_origin(const Scene& scene, const ReferenceTexel& texel, float epsilon) {
    return sample_origin_impl(scene, texel, epsilon);
}

std::vector<ReferenceTexel> reference_texels(const Scene& scene, int resolution) {
    if (resolution < 1 || resolution > 16384)
        throw std::runtime_error(cat("reference tracer: lightmap resolution ", resolution, " outside [1, 16384]"));
    const std::size_t count = std::size_t(resolution) * resolution;
    std::vector<float> depth(count, 2.0f);   // TSG depth: 0 centre inside, 0.5..1 edge texels; 2 = empty
    std::vector<ReferenceTexel> texel(count);
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& mesh = scene.meshes[m];
        if (mesh.uv1.size() != mesh.positions.size())
            throw std::runtime_error(cat("reference tracer: mesh ", m, " ('", mesh.name, "') has no lightmap uv1 (atlas the scene first)"));
        if (mesh.normals.size() != mesh.positions.size())
            throw std::runtime_error(cat("reference tracer: mesh ", m, " ('", mesh.name, "') has no normals"));
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
            std::array<glm::dvec3, 3> world;
            std::array<glm::vec3, 3> normal;
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t i = mesh.indices[3 * t + k];
                if (i >= mesh.positions.size())
                    throw std::runtime_error(cat("reference tracer: mesh ", m, " ('", mesh.name, "') index ", i, " out of range"));
                world[k] = glm::dvec3(mesh.positions[i]);
                normal[k] = mesh.normals[i];
            }
            const glm::dvec3 face = glm::cross(world[1] - world[0], world[2] - world[0]);
            const double world_area = glm::length(face);
            // No surface to stand for (zero area), or no texels to own (zero uv1 area).
            if (!(world_area > 0.0) || !std::isfinite(world_area)) continue;
            const atlas_detail::Tri2 uv = atlas_detail::texel_triangle(mesh, t, resolution);
            const double uv_area = (uv[1].x - uv[0].x) * (uv[2].y - uv[0].y) - (uv[2].x - uv[0].x) * (uv[1].y - uv[0].y);
            if (!(std::abs(uv_area) > 1e-12)) continue;
            atlas_detail::for_each_footprint_texel(uv, resolution, resolution, [&](int x, int y) {
                const glm::dvec2 centre(x + 0.5, y + 0.5);
                glm::dvec3 bary = barycentric(centre, uv[0], uv[1], uv[2]);
                const bool inside = bary.x >= -1e-5 && bary.y >= -1e-5 && bary.z >= -1e-5;
                float d = 0.0f;
                if (!inside) {
                    const glm::dvec2 c0 = closest_on_segment(centre, uv[0], uv[1]);
                    const glm::dvec2 c1 = closest_on_segment(centre, uv[1], uv[2]);
                    const glm::dvec2 c2 = closest_on_segment(centre, uv[2], uv[0]);
                    const double d0 = glm::distance(centre, c0), d1 = glm::distance(centre, c1), d2 = glm::distance(centre, c2);
                    const glm::dvec2 best = d0 <= d1 && d0 <= d2 ? c0 : (d1 <= d2 ? c1 : c2);
                    bary = glm::clamp(barycentric(best, uv[0], uv[1], uv[2]), 0.0, 1.0);
                    bary /= std::max(bary.x + bary.y + bary.z, 1e-12);
                    d = std::clamp(0.5f + 0.25f * static_cast<float>(std::min({d0, d1, d2})), 0.5f, 1.0f);
                }
                const std::size_t i = std::size_t(y) * resolution + x;
                if (!(d < depth[i])) return;   // the GPU's depth test: the first best claim wins
                depth[i] = d;
                ReferenceTexel& r = texel[i];
                r.x = x;
                r.y = y;
                r.kind = inside ? 1 : 2;
                r.mesh = static_cast<int>(m);
                r.triangle = static_cast<std::uint32_t>(t);
                r.position = glm::vec3(bary.x * world[0] + bary.y * world[1] + bary.z * world[2]);
                glm::vec3 n = float(bary.x) * normal[0] + float(bary.y) * normal[1] + float(bary.z) * normal[2];
                const float len = glm::length(n);
                // Opposite vertex normals can cancel: fall back to the face normal.
                r.normal = len > 1e-6f && std::isfinite(len) ? n / len : glm::vec3(face / world_area);
            });
        }
    }
    std::vector<ReferenceTexel> out;
    for (std::size_t i = 0; i < count; ++i)
        if (depth[i] <= 1.0f) out.push_back(texel[i]);
    return out;
}

namespace {

void check_options(const ReferenceOptions& o) {
    if (o.spp < 1) throw std::runtime_error(cat("reference tracer: spp must be at least 1 (got ", o.spp, ")"));
    if (o.max_bounces < 1)
        throw std::runtime_error(cat("reference tracer: max bounces must be at least 1 (got ", o.max_bounces, ")"));
    if (o.roulette_from < 1) throw std::runtime_error("reference tracer: roulette must start at bounce 1 or later");
    if (!(o.target_rel_se >= 0.0) || !std::isfinite(o.target_rel_se))
        throw std::runtime_error(cat("reference tracer: target relative SE must be >= 0 (got ", o.target_rel_se, ")"));
    if (o.max_spp != 0 && o.max_spp < o.spp)
        throw std::runtime_error(cat("reference tracer: max spp ", o.max_spp, " is below spp ", o.spp));
}

std::vector<TexelJob> texel_jobs(const Scene& scene, const std::vector<ReferenceTexel>& texels, float eps) {
    std::vector<TexelJob> jobs;
    jobs.reserve(texels.size());
    for (const ReferenceTexel& t : texels) jobs.push_back({&t, sample_origin_impl(scene, t, eps)});
    return jobs;
}

// A texel is done when its standard error is within the target, relative
// to its luminance or the floor (dark texels would never get there).
bool converged(const TexelSamples& s, double floor, double target) {
    return s.batches > 1 && s.std_error() <= target * std::max(s.luminance_mean(), floor);
}

double mean_unburied_luminance(const std::vector<TexelSamples>& samples) {
    double sum = 0.0;
    std::size_t n = 0;
    for (const TexelSamples& s : samples)
        if (!s.buried()) {
            sum += luminance(s.mean());
            ++n;
        }
    return n ? sum / double(n) : 0.0;
}

// What both passes over the texels need.
struct Sampling {
    const std::vector<TexelJob>& jobs;
    const ReferenceOptions& options;
    int batch = 1, max_spp = 1, threads = 1;
    const std::function<PathTracer()>& make_tracer;
    int per_axis() const { return static_cast<int>(std::lround(std::sqrt(batch))); }
};

// Every texel gets the minimum count, in whole batches, from its own random
// stream (so the schedule does not change the result).
std::vector<TexelSamples> pilot_pass(const Sampling& s, int resolution) {
    const int min_batches = (s.options.spp + s.batch - 1) / s.batch;
    std::vector<TexelSamples> samples(s.jobs.size());
    parallel_for(s.jobs.size(), 64, s.threads, "trace", s.options.progress, s.make_tracer,
                 [&](PathTracer& tracer, std::size_t i) {
                     const ReferenceTexel& t = *s.jobs[i].texel;
                     samples[i].rng = Rng(mix64(s.options.seed),
                                          mix64(std::uint64_t(t.y) * std::uint64_t(resolution) + std::uint64_t(t.x)));
                     for (int b = 0; b < min_batches; ++b) add_batch(tracer, s.jobs[i], s.per_axis(), samples[i]);
                 });
    return samples;
}

// Adaptive: more batches for each texel until it meets the target or the
// next batch would pass the cap. The pilot's mean sets the floor.
void converge_pass(const Sampling& s, std::vector<TexelSamples>& samples) {
    const double floor = std::max(0.01 * mean_unburied_luminance(samples), 1e-30), target = s.options.target_rel_se;
    std::vector<std::size_t> open;
    for (std::size_t i = 0; i < samples.size(); ++i)
        if (!samples[i].buried() && !converged(samples[i], floor, target)) open.push_back(i);
    parallel_for(open.size(), 4, s.threads, "converge", s.options.progress, s.make_tracer,
                 [&](PathTracer& tracer, std::size_t j) {
                     TexelSamples& texel = samples[open[j]];
                     while (!converged(texel, floor, target) && texel.paths + std::size_t(s.batch) <= std::size_t(s.max_spp))
                         add_batch(tracer, s.jobs[open[j]], s.per_axis(), texel);
                 });
}

void fill_result(const std::vector<ReferenceTexel>& texels, const std::vector<TexelSamples>& samples, ReferenceResult& result) {
    const int n = result.lightmap.width;
    ReferenceStats& st = result.stats;
    double sum_y = 0.0, sum_se = 0.0, sum_se2 = 0.0, sum_spp = 0.0;
    st.spp_min = std::numeric_limits<int>::max();
    for (std::size_t i = 0; i < texels.size(); ++i) {
        const ReferenceTexel& t = texels[i];
        const TexelSamples& s = samples[i];
        st.rays += s.rays;
        st.paths += s.paths;
        st.non_finite_samples += s.dropped;
        if (s.buried()) {
            ++st.buried_texels;
            continue;
        }
        const glm::vec3 mean = s.mean();
        const double se = s.std_error();
        float* px = result.lightmap.at(t.x, t.y);
        px[0] = mean.r;
        px[1] = mean.g;
        px[2] = mean.b;
        px[3] = static_cast<float>(se);
        result.valid[std::size_t(t.y) * n + t.x] = 1;
        ++st.valid_texels;
        sum_y += luminance(mean);
        sum_se += se;
        sum_se2 += se * se;
        sum_spp += double(s.paths);
        st.spp_min = std::min(st.spp_min, int(s.paths));
        st.spp_max = std::max(st.spp_max, int(s.paths));
    }
    if (!st.valid_texels) {
        st.spp_min = 0;
        return;
    }
    const double count = double(st.valid_texels);
    st.spp_mean = sum_spp / count;
    st.mean_luminance = sum_y / count;
    st.mean_std_error = sum_se / count;
    st.rms_std_error_over_mean = st.mean_luminance > 0.0 ? std::sqrt(sum_se2 / count) / st.mean_luminance : 0.0;
    const double floor = std::max(0.01 * st.mean_luminance, 1e-30);
    double rel = 0.0, rel_above = 0.0;
    for (const TexelSamples& s : samples) {
        if (s.buried()) continue;
        const double r = s.std_error() / std::max<double>(luminance(s.mean()), floor);
        rel += r;
        if (st.target_rel_se > 0.0 && r > st.target_rel_se) {
            ++st.texels_above_target;
            rel_above += r;
        }
    }
    st.mean_relative_std_error = rel / count;
    st.above_target_share = rel > 0.0 ? rel_above / rel : 0.0;
}

}  // namespace

ReferenceResult trace_reference(const Scene& scene, const ReferenceOptions& options) {
    check_options(options);
    const auto start = std::chrono::steady_clock::now();
    const int n = options.lightmap;
    const std::vector<ReferenceTexel> texels = reference_texels(scene, n);

    ReferenceResult result;
    result.lightmap.width = result.lightmap.height = n;
    result.lightmap.rgba.assign(std::size_t(n) * n * 4, 0.0f);
    for (std::size_t i = 3; i < result.lightmap.rgba.size(); i += 4) result.lightmap.rgba[i] = -1.0f;
    result.valid.assign(std::size_t(n) * n, 0);
    ReferenceStats& st = result.stats;
    st.lightmap = n;
    st.spp = options.spp;
    st.max_spp = options.max_spp > 0 ? options.max_spp : options.spp;
    st.target_rel_se = options.target_rel_se;
    st.max_bounces = options.max_bounces;
    st.seed = options.seed;
    st.surface_texels = texels.size();

    const RayScene rays(scene);
    const EmitterSet emitters(scene, rays);
    st.emissive_triangles = emitters.size();
    std::vector<PunctualLight> lights;
    for (const Light& l : scene.lights) lights.push_back(prepare_light(l));
    const float eps = ray_epsilon_impl(scene);
    const std::vector<TexelJob> jobs = texel_jobs(scene, texels, eps);
    st.threads = thread_count(options.threads);
    const std::function<PathTracer()> make_tracer = [&] { return PathTracer(rays, emitters, lights, options, eps); };

    st.batch_size = batch_size(options.spp);
    const Sampling sampling{jobs, options, st.batch_size, st.max_spp, st.threads, make_tracer};
    std::vector<TexelSamples> samples = pilot_pass(sampling, n);
    if (options.target_rel_se > 0.0 && st.max_spp > options.spp) converge_pass(sampling, samples);
    fill_result(texels, samples, result);
    result.classes = classify_texels(scene, jobs, n, st.threads, make_tracer);
    if (st.non_finite_samples) log_warn("reference tracer: dropped ", st.non_finite_samples, " non-finite path samples");
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

std::vector<std::uint8_t> reference_surface_classes(const Scene& scene, int resolution) {
    const std::vector<ReferenceTexel> texels = reference_texels(scene, resolution);
    const RayScene rays(scene);
    const EmitterSet emitters(scene, rays);
    const std::vector<PunctualLight> no_lights;
    const ReferenceOptions options;
    const float eps = ray_epsilon_impl(scene);
    return classify_texels(scene, texel_jobs(scene, texels, eps), resolution, thread_count(0),
                           [&] { return PathTracer(rays, emitters, no_lights, options, eps); });
}

// The scene part is shared by samplers that differ in their lights only.
struct TexelPathSampler::Impl {
    struct Geometry {
        Geometry(const Scene& scene, int resolution)
            : texels(reference_texels(scene, resolution)), rays(scene), emitters(scene, rays), eps(ray_epsilon_impl(scene)) {
            for (const ReferenceTexel& t : texels) origins.push_back(sample_origin_impl(scene, t, eps));
        }
        std::vector<ReferenceTexel> texels;
        RayScene rays;
        EmitterSet emitters;
        float eps;
        std::vector<glm::vec3> origins;
    };
    std::shared_ptr<const Geometry> geometry;
    std::vector<PunctualLight> lights;
    ReferenceOptions options;
};

TexelPathSampler::TexelPathSampler(const Scene& scene, int resolution, int max_bounces, int roulette_from, std::uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
    impl_->options.max_bounces = max_bounces;
    impl_->options.roulette_from = roulette_from;
    impl_->options.seed = seed;
    check_options(impl_->options);
    impl_->geometry = std::make_shared<const Impl::Geometry>(scene, resolution);
    for (const Light& l : scene.lights) impl_->lights.push_back(prepare_light(l));
}

TexelPathSampler::TexelPathSampler(const TexelPathSampler& other, const std::vector<Light>& lights)
    : impl_(std::make_unique<Impl>()) {
    impl_->geometry = other.impl_->geometry;
    impl_->options = other.impl_->options;
    for (const Light& l : lights) impl_->lights.push_back(prepare_light(l));
}

TexelPathSampler::~TexelPathSampler() = default;
std::size_t TexelPathSampler::texel_count() const { return impl_->geometry->texels.size(); }
const ReferenceTexel& TexelPathSampler::texel(std::size_t i) const { return impl_->geometry->texels[i]; }

glm::vec3 gradient_fit(glm::vec3 moment, glm::vec3 normal) {
    const float along = glm::dot(moment, normal);
    return 4.0f * (moment - along * normal) + 18.0f * along * normal;
}

void TexelPathSampler::add_paths(std::size_t i, int paths, Sums& s) const {
    const Impl::Geometry& g = *impl_->geometry;
    PathTracer tracer(g.rays, g.emitters, impl_->lights, impl_->options, g.eps);
    const ReferenceTexel& t = g.texels[i];
    const auto done = static_cast<std::uint64_t>(s.paths + s.dropped);
    Rng rng(mix64(impl_->options.seed), mix64((std::uint64_t(i) << 24) ^ done));
    // First directions: path k of a texel takes point k of the R2 sequence
    // (Roberts 2018), shifted by a per-texel random rotation: every path is
    // still uniform on the square (unbiased), and a texel's paths so far
    // cover it evenly, as the reference's stratified batches do (lower
    // variance; the per-path variance then overstates the SE a little).
    Rng shift(mix64(impl_->options.seed ^ 0x5eedULL), mix64(std::uint64_t(i)));
    const double r0 = shift.uniform(), r1 = shift.uniform();
    for (int k = 0; k < paths; ++k) {
        const double n = double(done + std::uint64_t(k));
        const float u1 = float(std::fmod(r0 + n * 0.7548776662466927, 1.0));
        const float u2 = float(std::fmod(r1 + n * 0.5698402909980532, 1.0));
        const glm::vec3 first = cosine_direction(t.normal, u1, u2);
        const PathResult r = tracer.trace(g.origins[i], t.normal, first, rng);
        const glm::vec3 L = r.radiance;
        if (!std::isfinite(L.r) || !std::isfinite(L.g) || !std::isfinite(L.b)) {
            s.dropped += 1.0f;
            continue;
        }
        const float y = luminance(L);
        // Each part of the path's light weighs the direction it arrived from.
        const float y_origin = luminance(r.origin_emission);
        const glm::vec3 anchor = (2.0f / 3.0f) * t.normal;
        glm::vec3 m = (y - y_origin) * (first - anchor);
        if (y_origin > 0.0f) m += y_origin * (r.origin_emission_dir - anchor);
        s.y_dir += m;
        const glm::vec3 fitted = gradient_fit(m, t.normal);
        s.y_dir_norm2 += glm::dot(fitted, fitted);
        s.rgb += L;
        s.paths += 1.0f;
        s.sum_y += y;
        s.sum_y2 += y * y;
        s.back += r.first_hit_back ? 1.0f : 0.0f;
    }
}

std::vector<CapEstimate> trace_specular_caps(const Scene& scene, const std::vector<SpecularCap>& caps,
                                             const ReferenceOptions& options) {
    check_options(options);
    const RayScene rays(scene);
    const EmitterSet emitters(scene, rays);
    std::vector<PunctualLight> lights;
    for (const Light& l : scene.lights) lights.push_back(prepare_light(l));
    const float eps = ray_epsilon_impl(scene);
    const int batch = batch_size(options.spp), per_axis = static_cast<int>(std::lround(std::sqrt(batch)));
    const int batches = std::max(2, (options.spp + batch - 1) / batch);   // two at least: the SE needs a spread
    std::vector<CapEstimate> out(caps.size());
    parallel_for(caps.size(), 64, thread_count(options.threads), "specular", options.progress,
                 [&] { return PathTracer(rays, emitters, lights, options, eps); },
                 [&](PathTracer& tracer, std::size_t i) {
                     const SpecularCap& c = caps[i];
                     if (!(glm::dot(c.normal, c.normal) > 0.5f) || !(glm::dot(c.axis, c.axis) > 0.5f)) return;
                     const glm::vec3 origin = c.position + c.normal * eps;
                     const float cos_max = 1.0f / std::sqrt(1.0f + c.tan_half * c.tan_half);
                     Rng rng(mix64(options.seed), mix64(std::uint64_t(i)));
                     double sum = 0.0, mean = 0.0, m2 = 0.0;
                     std::size_t count = 0;
                     int counted_batches = 0;
                     for (int b = 0; b < batches; ++b) {
                         double batch_sum = 0.0;
                         int batch_count = 0;
                         for (int p = 0; p < per_axis * per_axis; ++p) {
                             const float u1 = (p / per_axis + rng.uniform()) / per_axis;
                             const float u2 = (p % per_axis + rng.uniform()) / per_axis;
                             const glm::vec3 dir = cap_direction(c.axis, cos_max, u1, u2);
                             if (glm::dot(dir, c.normal) <= 0.0f) continue;   // below the surface: no light
                             const float y = luminance(tracer.trace(origin, c.normal, dir, rng,
                                                                    PathTracer::Along::Direction).radiance);
                             if (!std::isfinite(y)) continue;
                             batch_sum += y;
                             ++batch_count;
                         }
                         if (!batch_count) continue;
                         sum += batch_sum;
                         count += batch_count;
                         const double y = batch_sum / batch_count, delta = y - mean;
                         mean += delta / ++counted_batches;
                         m2 += delta * (y - mean);
                     }
                     if (!count) return;
                     out[i].luminance = float(sum / double(count));
                     out[i].std_error = counted_batches > 1
                                            ? float(std::sqrt(m2 / (counted_batches - 1) / counted_batches))
                                            : out[i].luminance;
                     out[i].paths = int(count);
                 });
    return out;
}

struct InsideTest::Rays {
    explicit Rays(const Scene& scene) : scene(scene) {}
    RayScene scene;
};

InsideTest::InsideTest(const Scene& scene) : rays_(std::make_unique<Rays>(scene)) {}
InsideTest::~InsideTest() = default;

bool InsideTest::inside(glm::vec3 p) const {
    constexpr int kRays = 32;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    int back = 0;
    for (int i = 0; i < kRays; ++i) {
        // A spherical Fibonacci set: directions spread evenly, the same every call.
        const float z = 1.0f - (2.0f * i + 1.0f) / kRays, r = std::sqrt(std::max(0.0f, 1.0f - z * z));
        const float phi = 2.39996323f * i;
        const glm::vec3 dir(r * std::cos(phi), r * std::sin(phi), z);
        RTCRayHit rh{};
        rh.ray.org_x = p.x; rh.ray.org_y = p.y; rh.ray.org_z = p.z;
        rh.ray.dir_x = dir.x; rh.ray.dir_y = dir.y; rh.ray.dir_z = dir.z;
        rh.ray.tfar = kInf;
        rh.ray.mask = 0xFFFFFFFFu;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(rays_->scene.get(), &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
        back += glm::dot(dir, rays_->scene.mesh(rh.hit.geomID).face_normal[rh.hit.primID]) > 0.0f;
    }
    return 2 * back > kRays;
}

std::vector<std::uint8_t> reference_mask(const FloatImage& reference) {
    std::vector<std::uint8_t> mask(std::size_t(reference.width) * reference.height, 0);
    for (std::size_t i = 0; i < mask.size() && i * 4 + 3 < reference.rgba.size(); ++i)
        mask[i] = reference.rgba[i * 4 + 3] >= 0.0f;
    return mask;
}

}  // namespace lc
