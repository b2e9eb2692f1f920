// The reference path tracer: texel sample points (a CPU copy of the TSG's
// rules), an Embree scene with alpha-mask filters, and per-texel path tracing
// with next-event estimation. See reference_tracer.h and docs/reference.md.
#include "gi/reference_tracer.h"

#include "engine/atlas_raster.h"
#include "engine/log.h"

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

// Cosine-weighted direction around unit n (Duff et al. 2017 frame, as
// shaders/gi/cone_trace.glsl's lc_tangent_frame).
glm::vec3 cosine_direction(glm::vec3 n, Rng& rng) {
    const float u1 = rng.uniform(), u2 = rng.uniform();
    const float r = std::sqrt(u1), phi = glm::two_pi<float>() * u2;
    const float x = r * std::cos(phi), y = r * std::sin(phi), z = std::sqrt(std::max(0.0f, 1.0f - u1));
    const float s = n.z >= 0.0f ? 1.0f : -1.0f;
    const float a = -1.0f / (s + n.z);
    const float b = n.x * n.y * a;
    const glm::vec3 t(1.0f + s * n.x * n.x * a, s * b, -s * n.x);
    const glm::vec3 bt(b, s + n.y * n.y * a, -n.y);
    return glm::normalize(x * t + y * bt + z * n);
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
// Paths.

struct PathResult {
    glm::vec3 radiance{0.0f};
    bool first_hit_back = false;
    std::size_t rays = 0;
};

class PathTracer {
public:
    PathTracer(const RayScene& rays, const std::vector<PunctualLight>& lights, const ReferenceOptions& o, float epsilon)
        : rays_(rays), lights_(lights), options_(o), eps_(epsilon) {
        rtcInitIntersectContext(&ctx_);
    }

    // Radiance arriving at `origin` along `dir`, from surfaces only (the
    // punctual lights reach it only through what they light).
    PathResult trace(glm::vec3 origin, glm::vec3 dir, Rng& rng) {
        PathResult r;
        glm::vec3 throughput(1.0f);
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
            if (front || m.material->double_sided) r.radiance += throughput * m.material->emission();

            const std::uint32_t* ix = &m.mesh->indices[3 * std::size_t(tri)];
            const glm::vec3 p = (1.0f - u - v) * m.mesh->positions[ix[0]] + u * m.mesh->positions[ix[1]] +
                                v * m.mesh->positions[ix[2]];
            const glm::vec3 albedo = glm::vec3(m.base_color(tri, u, v)) * (1.0f - m.material->metallic);
            const glm::vec3 q = p + ng * eps_;
            // Next-event estimation: Lambertian reflection of each punctual light.
            for (const PunctualLight& light : lights_) {
                const LightSample s = sample_light(light, q);
                const float c = glm::dot(ng, s.l);
                if (c <= 0.0f || luminance(s.irradiance) <= 0.0f) continue;
                RTCRay shadow;
                set_ray(shadow, q, s.l, std::isinf(s.distance) ? kInf : s.distance * (1.0f - 1e-5f) - eps_);
                if (!(shadow.tfar > 0.0f)) continue;
                rtcOccluded1(rays_.get(), &ctx_, &shadow);
                ++r.rays;
                if (shadow.tfar >= 0.0f) r.radiance += throughput * albedo * glm::one_over_pi<float>() * s.irradiance * c;
            }
            // Continue: cosine sampling cancels cos / pi, leaving the albedo.
            throughput *= albedo;
            if (bounce >= options_.roulette_from) {
                const float keep = std::min(std::max({throughput.r, throughput.g, throughput.b}), 0.95f);
                if (!(keep > 0.0f) || rng.uniform() >= keep) break;
                throughput /= keep;
            } else if (throughput == glm::vec3(0.0f)) {
                break;
            }
            origin = q;
            dir = cosine_direction(ng, rng);
        }
        return r;
    }

private:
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
    const std::vector<PunctualLight>& lights_;
    const ReferenceOptions& options_;
    float eps_;
    RTCIntersectContext ctx_;
};

struct TexelEstimate {
    glm::vec3 mean{0.0f};
    float std_error = 0.0f;
    bool buried = false;
    std::size_t rays = 0, dropped = 0;
};

// Where a texel's paths start: its surface point moved off the surface along
// the normal and, by twice that, towards the triangle's centroid. The second
// part matters for edge texels, whose point lies on the triangle's edge:
// there, in a corner, the point is also on the neighbouring wall's plane and
// half the rays would slip through it or hit its back.
glm::vec3 sample_origin(const Scene& scene, const ReferenceTexel& t, float eps) {
    const Mesh& mesh = scene.meshes[t.mesh];
    const std::uint32_t* ix = &mesh.indices[3 * std::size_t(t.triangle)];
    const glm::vec3 centroid = (mesh.positions[ix[0]] + mesh.positions[ix[1]] + mesh.positions[ix[2]]) / 3.0f;
    const glm::vec3 to_centre = centroid - t.position;
    const float d = glm::length(to_centre);
    glm::vec3 p = t.position;
    if (d > 0.0f && std::isfinite(d)) p += to_centre * (std::min(2.0f * eps, 0.5f * d) / d);
    return p + t.normal * eps;
}

TexelEstimate estimate_texel(PathTracer& tracer, const ReferenceTexel& t, glm::vec3 origin, int spp, std::uint64_t seed,
                             int resolution) {
    Rng rng(mix64(seed), mix64(std::uint64_t(t.y) * std::uint64_t(resolution) + std::uint64_t(t.x)));
    // Welford on luminance for the standard error; RGB summed in double.
    glm::dvec3 sum(0.0);
    double mean_y = 0.0, m2 = 0.0;
    int n = 0, back = 0;
    TexelEstimate e;
    for (int s = 0; s < spp; ++s) {
        const PathResult r = tracer.trace(origin, cosine_direction(t.normal, rng), rng);
        e.rays += r.rays;
        back += r.first_hit_back;
        const glm::vec3 L = r.radiance;
        if (!std::isfinite(L.r) || !std::isfinite(L.g) || !std::isfinite(L.b)) {
            ++e.dropped;
            continue;
        }
        sum += glm::dvec3(L);
        ++n;
        const double y = luminance(L), delta = y - mean_y;
        mean_y += delta / n;
        m2 += delta * (y - mean_y);
    }
    // Most first hits on back faces: the point lies inside or behind geometry
    // (a floor under a block), which the client never sees; the cone tracer's
    // "buried" flag leaves such texels to dilation.
    e.buried = 2 * back > spp;
    if (n > 0) e.mean = glm::vec3(sum / double(n));
    if (n > 1) e.std_error = static_cast<float>(std::sqrt(m2 / (n - 1) / n));
    return e;
}

}  // namespace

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

ReferenceResult trace_reference(const Scene& scene, const ReferenceOptions& options) {
    if (options.spp < 1) throw std::runtime_error(cat("reference tracer: spp must be at least 1 (got ", options.spp, ")"));
    if (options.max_bounces < 1)
        throw std::runtime_error(cat("reference tracer: max bounces must be at least 1 (got ", options.max_bounces, ")"));
    if (options.roulette_from < 1) throw std::runtime_error("reference tracer: roulette must start at bounce 1 or later");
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
    st.max_bounces = options.max_bounces;
    st.seed = options.seed;
    st.surface_texels = texels.size();

    const RayScene rays(scene);
    std::vector<PunctualLight> lights;
    for (const Light& l : scene.lights) lights.push_back(prepare_light(l));
    // Ray origins move off the surface by a scene-relative epsilon: enough
    // float ulps at the scene's largest coordinates, far below any feature.
    const Bounds b = scene.bounds();
    const float extent = std::max({glm::length(b.extent()), std::abs(b.min.x), std::abs(b.min.y), std::abs(b.min.z),
                                   std::abs(b.max.x), std::abs(b.max.y), std::abs(b.max.z)});
    const float eps = std::max(5e-5f * extent, 1e-30f);

    // Rows of texels, handed out dynamically; each texel has its own random
    // stream, so the schedule does not change the result.
    std::vector<std::size_t> row_begin(std::size_t(n) + 1, 0);
    for (const ReferenceTexel& t : texels) ++row_begin[std::size_t(t.y) + 1];
    for (int y = 0; y < n; ++y) row_begin[y + 1] += row_begin[y];   // texels are sorted by row already
    int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
    threads = std::clamp(threads, 1, std::max(1, n));
    st.threads = threads;
    std::vector<TexelEstimate> estimate(texels.size());
    std::atomic<int> next_row{0};
    std::atomic<std::size_t> texels_done{0};
    auto worker = [&] {
        PathTracer tracer(rays, lights, options, eps);
        for (int y; (y = next_row.fetch_add(1)) < n;) {
            for (std::size_t i = row_begin[y]; i < row_begin[y + 1]; ++i)
                estimate[i] = estimate_texel(tracer, texels[i], sample_origin(scene, texels[i], eps), options.spp,
                                             options.seed, n);
            texels_done += row_begin[y + 1] - row_begin[y];
        }
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    if (options.progress) {
        while (texels_done.load() < texels.size()) {
            options.progress("trace", float(texels_done.load()) / float(std::max<std::size_t>(texels.size(), 1)));
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
    }
    for (std::thread& t : pool) t.join();
    if (options.progress) options.progress("trace", 1.0f);

    double sum_y = 0.0, sum_se = 0.0;
    for (std::size_t i = 0; i < texels.size(); ++i) {
        const ReferenceTexel& t = texels[i];
        const TexelEstimate& e = estimate[i];
        st.rays += e.rays;
        st.non_finite_samples += e.dropped;
        if (e.buried) {
            ++st.buried_texels;
            continue;
        }
        float* px = result.lightmap.at(t.x, t.y);
        px[0] = e.mean.r;
        px[1] = e.mean.g;
        px[2] = e.mean.b;
        px[3] = e.std_error;
        result.valid[std::size_t(t.y) * n + t.x] = 1;
        ++st.valid_texels;
        sum_y += luminance(e.mean);
        sum_se += e.std_error;
    }
    st.paths = texels.size() * std::size_t(options.spp);
    if (st.valid_texels) {
        st.mean_luminance = sum_y / double(st.valid_texels);
        st.mean_std_error = sum_se / double(st.valid_texels);
        const double floor = std::max(0.01 * st.mean_luminance, 1e-30);
        double rel = 0.0;
        for (std::size_t i = 0; i < texels.size(); ++i)
            if (!estimate[i].buried) rel += estimate[i].std_error / std::max<double>(luminance(estimate[i].mean), floor);
        st.mean_relative_std_error = rel / double(st.valid_texels);
    }
    if (st.non_finite_samples) log_warn("reference tracer: dropped ", st.non_finite_samples, " non-finite path samples");
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

std::vector<std::uint8_t> reference_mask(const FloatImage& reference) {
    std::vector<std::uint8_t> mask(std::size_t(reference.width) * reference.height, 0);
    for (std::size_t i = 0; i < mask.size() && i * 4 + 3 < reference.rgba.size(); ++i)
        mask[i] = reference.rgba[i * 4 + 3] >= 0.0f;
    return mask;
}

}  // namespace lc
