#include "gi/gpu_path_tracer.h"

#include "engine/image_io.h"
#include "engine/log.h"
#include "gi/bvh.h"
#include "gi/reference_tracer.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace lc {
namespace {

float luminance(glm::vec3 c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

template <class T>
void upload(Buffer& buffer, const std::vector<T>& data) {
    buffer = Buffer::create();
    // Zero-length storage is not allowed: one dummy element keeps the binding valid.
    const GLsizeiptr bytes = std::max<GLsizeiptr>(GLsizeiptr(data.size() * sizeof(T)), 16);
    glNamedBufferStorage(buffer.id(), bytes, data.empty() ? nullptr : data.data(), GL_DYNAMIC_STORAGE_BIT);
}

// Box-filtered resample of an sRGB image to size x size, averaging in linear light.
std::vector<std::uint8_t> resample(const Image& img, int size) {
    std::vector<std::uint8_t> out(std::size_t(size) * size * 4, 255);
    if (img.width <= 0 || img.height <= 0 || img.rgba.size() < std::size_t(img.width) * img.height * 4) return out;
    for (int y = 0; y < size; ++y) {
        const int y0 = y * img.height / size, y1 = std::max(y0 + 1, (y + 1) * img.height / size);
        for (int x = 0; x < size; ++x) {
            const int x0 = x * img.width / size, x1 = std::max(x0 + 1, (x + 1) * img.width / size);
            glm::dvec4 sum(0.0);
            for (int j = y0; j < y1; ++j)
                for (int i = x0; i < x1; ++i) {
                    const std::uint8_t* p = &img.rgba[(std::size_t(j) * img.width + i) * 4];
                    sum += glm::dvec4(srgb_to_linear(p[0] / 255.0f), srgb_to_linear(p[1] / 255.0f),
                                      srgb_to_linear(p[2] / 255.0f), p[3] / 255.0);
                }
            sum /= double((y1 - y0) * (x1 - x0));
            std::uint8_t* o = &out[(std::size_t(y) * size + x) * 4];
            for (int c = 0; c < 3; ++c)
                o[c] = static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(linear_to_srgb(float(sum[c])), 0.0f, 1.0f)));
            o[3] = static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(sum.w, 0.0, 1.0)));
        }
    }
    return out;
}

// The outside of a triangle: where its vertex normals point (what the TSG and
// the reference use), even where the winding disagrees. Zero if degenerate.
glm::vec3 oriented_face_normal(const Mesh& mesh, std::size_t t) {
    const std::uint32_t* ix = &mesh.indices[3 * t];
    const glm::vec3 a = mesh.positions[ix[0]], b = mesh.positions[ix[1]], c = mesh.positions[ix[2]];
    glm::vec3 n = glm::cross(b - a, c - a);
    const float len = glm::length(n);
    if (!(len > 0.0f) || !std::isfinite(len)) return glm::vec3(0.0f);
    n /= len;
    glm::vec3 vn = n;
    if (mesh.normals.size() == mesh.positions.size()) vn = mesh.normals[ix[0]] + mesh.normals[ix[1]] + mesh.normals[ix[2]];
    return glm::dot(n, vn) < 0.0f ? -n : n;
}

}  // namespace

float TexelEstimate::std_error() const {
    if (paths < 2.0f) return 0.0f;
    const double mean = double(sum_y) / paths;
    const double var = std::max(0.0, (double(sum_y2) - paths * mean * mean) / (paths - 1.0));
    return static_cast<float>(std::sqrt(var / paths));
}

glm::vec3 directional_gradient(glm::vec3 y_dir_sum, float sum_y, glm::vec3 normal, float range) {
    if (!(sum_y > 0.0f)) return glm::vec3(0.0f);
    // The paths' count cancels in the ratio.
    return glm::clamp(gradient_fit(y_dir_sum, normal) / sum_y, glm::vec3(-range), glm::vec3(range));
}

float TexelEstimate::gradient_variance(glm::vec3 normal) const {
    if (paths < 2.0f || !(sum_y > 0.0f)) return 0.0f;
    const double n = paths, y = double(sum_y) / n;
    const glm::vec3 mean = gradient_fit(y_dir, normal) / float(n);
    const double var = std::max(0.0, (double(y_dir_norm2) - n * double(glm::dot(mean, mean))) / (n - 1.0));
    return static_cast<float>(var / (y * y));
}

GpuPathTracer::GpuPathTracer(const Scene& scene, int resolution, const PathTracerOptions& options)
    : resolution_(resolution),
      options_(options),
      program_({{GL_COMPUTE_SHADER, "path_trace_texels.comp"}}, {LightSet::max_lights_define()}) {
    if (options.max_bounces < 1 || options.roulette_from < 1 || options.texture_size < 1)
        throw std::runtime_error("path tracer: max bounces, roulette start and texture size must be at least 1");
    epsilon_ = reference_ray_epsilon(scene);

    // Base colour images in use: one layer each.
    std::map<int, int> layer_of;
    for (const Mesh& mesh : scene.meshes) {
        if (mesh.material < 0 || std::size_t(mesh.material) >= scene.materials.size())
            throw std::runtime_error(cat("path tracer: mesh '", mesh.name, "' has no material ", mesh.material));
        const int img = scene.materials[mesh.material].base_color_image;
        if (img >= 0 && std::size_t(img) < scene.images.size() && mesh.uv0.size() == mesh.positions.size())
            layer_of.emplace(img, int(layer_of.size()));
    }
    int size = 1;
    for (const auto& [img, layer] : layer_of) size = std::max({size, scene.images[img].width, scene.images[img].height});
    size = std::min(size, options.texture_size);
    layers_ = Texture::create(GL_TEXTURE_2D_ARRAY);
    const int layers = std::max<int>(1, int(layer_of.size()));
    glTextureStorage3D(layers_.id(), 1, GL_SRGB8_ALPHA8, size, size, layers);
    for (const auto& [img, layer] : layer_of) {
        const std::vector<std::uint8_t> pixels = resample(scene.images[img], size);
        glTextureSubImage3D(layers_.id(), 0, 0, 0, layer, size, size, 1, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
    }
    if (layer_of.empty()) {
        const std::uint8_t white[4] = {255, 255, 255, 255};
        glTextureSubImage3D(layers_.id(), 0, 0, 0, 0, 1, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, white);
    }
    glTextureParameteri(layers_.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(layers_.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(layers_.id(), GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTextureParameteri(layers_.id(), GL_TEXTURE_WRAP_T, GL_REPEAT);

    // Materials: base colour; emission + double-sided; metallic, cutoff, layer.
    std::vector<glm::vec4> materials;
    for (const Material& m : scene.materials) {
        const int img = m.base_color_image;
        const auto layer = layer_of.find(img);
        const float cutoff = m.alpha_mode == AlphaMode::Opaque ? -1.0f : m.alpha_mode == AlphaMode::Mask ? m.alpha_cutoff : 0.5f;
        const glm::vec3 e = m.emission();
        const bool emits = luminance(e) > 0.0f && std::isfinite(luminance(e));
        materials.push_back(m.base_color);
        materials.emplace_back(emits ? e : glm::vec3(0.0f), m.double_sided ? 1.0f : 0.0f);
        materials.emplace_back(m.metallic, cutoff, layer == layer_of.end() ? -1.0f : float(layer->second), 0.0f);
    }

    // Triangles, in BVH order.
    std::vector<glm::vec3> corners;
    struct Source { std::uint32_t mesh, tri; };
    std::vector<Source> source;
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& mesh = scene.meshes[m];
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t i = mesh.indices[3 * t + k];
                if (i >= mesh.positions.size())
                    throw std::runtime_error(cat("path tracer: mesh '", mesh.name, "' index ", i, " out of range"));
                corners.push_back(mesh.positions[i]);
            }
            source.push_back({std::uint32_t(m), std::uint32_t(t)});
        }
    }
    const Bvh bvh = build_bvh(corners);
    bvh_depth_ = bvh.depth;
    if (bvh.depth >= 64) throw std::runtime_error(cat("path tracer: BVH depth ", bvh.depth, " exceeds the traversal stack (64)"));
    triangles_ = source.size();

    // Emissive triangles by power, as the reference's EmitterSet.
    std::vector<double> power(triangles_, 0.0);
    std::vector<float> area(triangles_, 0.0f);
    double total = 0.0;
    for (std::size_t s = 0; s < triangles_; ++s) {
        const Source src = source[bvh.order[s]];
        const Mesh& mesh = scene.meshes[src.mesh];
        const Material& mat = scene.materials[mesh.material];
        const float le = luminance(mat.emission());
        if (!(le > 0.0f) || !std::isfinite(le)) continue;
        const glm::vec3 a = corners[3 * bvh.order[s]], b = corners[3 * bvh.order[s] + 1], c = corners[3 * bvh.order[s] + 2];
        area[s] = 0.5f * glm::length(glm::cross(b - a, c - a));
        if (!(area[s] > 0.0f) || !std::isfinite(area[s]) || oriented_face_normal(mesh, src.tri) == glm::vec3(0.0f)) continue;
        power[s] = double(le) * area[s] * (mat.double_sided ? 2.0 : 1.0);
        total += power[s];
    }
    std::vector<glm::vec2> emitters;
    std::vector<glm::vec4> geom, shade;
    geom.reserve(3 * triangles_);
    shade.reserve(3 * triangles_);
    double running = 0.0;
    for (std::size_t s = 0; s < triangles_; ++s) {
        const std::uint32_t t = bvh.order[s];
        const Source src = source[t];
        const Mesh& mesh = scene.meshes[src.mesh];
        const Material& mat = scene.materials[mesh.material];
        std::uint32_t material_bits = std::uint32_t(mesh.material);
        const bool has_layer = layer_of.count(mat.base_color_image) && mesh.uv0.size() == mesh.positions.size();
        if (mat.alpha_mode != AlphaMode::Opaque) material_bits |= 0x80000000u;
        if (has_layer) material_bits |= 0x40000000u;   // a mesh without uv0 is not textured (as the reference)
        float area_pdf = 0.0f;
        if (power[s] > 0.0) {
            running += power[s];
            emitters.emplace_back(glm::uintBitsToFloat(std::uint32_t(s)), float(running / total));
            area_pdf = float(power[s] / total / area[s]);
        }
        const glm::vec3 a = corners[3 * t], b = corners[3 * t + 1], c = corners[3 * t + 2];
        geom.emplace_back(a, glm::uintBitsToFloat(material_bits));
        geom.emplace_back(b - a, area_pdf);
        geom.emplace_back(c - a, 0.0f);
        shade.emplace_back(oriented_face_normal(mesh, src.tri), 0.0f);
        glm::vec2 uv[3] = {glm::vec2(0.0f), glm::vec2(0.0f), glm::vec2(0.0f)};
        if (has_layer)
            for (int k = 0; k < 3; ++k) uv[k] = mesh.uv0[mesh.indices[3 * std::size_t(src.tri) + k]];
        shade.emplace_back(uv[0], uv[1]);
        shade.emplace_back(uv[2], 0.0f, 0.0f);
    }
    if (!emitters.empty()) emitters.back().y = 2.0f;   // rounding never leaves u past the last interval
    std::vector<glm::vec4> nodes;
    nodes.reserve(2 * bvh.nodes.size());
    for (const BvhNode& n : bvh.nodes) {
        nodes.emplace_back(n.lo, glm::uintBitsToFloat(n.second_or_first));
        nodes.emplace_back(n.hi, glm::uintBitsToFloat(n.count));
    }
    upload(nodes_, nodes);
    upload(tri_geom_, geom);
    upload(tri_shade_, shade);
    upload(materials_, materials);
    upload(emitters_, emitters);

    // Texels: the reference's points.
    const std::vector<ReferenceTexel> texels = reference_texels(scene, resolution);
    std::vector<glm::vec4> texel_data;
    std::vector<GLint> map(std::size_t(resolution) * resolution, -1);
    std::vector<GLuint> all;
    for (const ReferenceTexel& t : texels) {
        const glm::vec3 origin = reference_path_origin(scene, t, epsilon_);
        map[std::size_t(t.y) * resolution + t.x] = GLint(texels_.size());
        all.push_back(GLuint(texels_.size()));
        texels_.emplace_back(t.x, t.y);
        normals_.push_back(t.normal);
        texel_data.emplace_back(origin, glm::uintBitsToFloat(std::uint32_t(t.x) | (std::uint32_t(t.y) << 16)));
        texel_data.emplace_back(t.normal, 0.0f);
    }
    upload(texel_data_, texel_data);
    upload(all_work_, all);
    texel_map_ = Texture::create(GL_TEXTURE_2D);
    glTextureStorage2D(texel_map_.id(), 1, GL_R32I, resolution, resolution);
    glTextureSubImage2D(texel_map_.id(), 0, 0, 0, resolution, resolution, GL_RED_INTEGER, GL_INT, map.data());
    sum_ = Buffer::create();
    moments_ = Buffer::create();
    directions_ = Buffer::create();
    const GLsizeiptr bytes = std::max<GLsizeiptr>(GLsizeiptr(texels_.size() * sizeof(glm::vec4)), 16);
    glNamedBufferStorage(sum_.id(), bytes, nullptr, GL_DYNAMIC_STORAGE_BIT);
    glNamedBufferStorage(moments_.id(), bytes, nullptr, GL_DYNAMIC_STORAGE_BIT);
    glNamedBufferStorage(directions_.id(), bytes, nullptr, GL_DYNAMIC_STORAGE_BIT);
    truncated_ = Buffer::create();
    glNamedBufferStorage(truncated_.id(), sizeof(GLuint), nullptr, GL_DYNAMIC_STORAGE_BIT);
    const GLuint zero = 0;
    glClearNamedBufferData(truncated_.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    reset();
    log_info("path tracer: ", triangles_, " triangles (BVH ", bvh.nodes.size(), " nodes, depth ", bvh.depth, "), ",
             emitters.size(), " emissive, ", layer_of.size(), " texture layers of ", size, "^2, ", texels_.size(), " texels");
}

void GpuPathTracer::reset() {
    const float zero = 0.0f;
    glClearNamedBufferData(sum_.id(), GL_R32F, GL_RED, GL_FLOAT, &zero);
    glClearNamedBufferData(moments_.id(), GL_R32F, GL_RED, GL_FLOAT, &zero);
    glClearNamedBufferData(directions_.id(), GL_R32F, GL_RED, GL_FLOAT, &zero);
}

void GpuPathTracer::trace(const LightSet& lights, GLuint work, std::uint32_t offset, std::uint32_t count, int paths,
                          StageTimer* timer) {
    if (count == 0 || paths <= 0) return;
    StageScope stage(timer, "refine");
    program_.use();
    glProgramUniform1ui(program_.id(), program_.location("u_offset"), offset);
    glProgramUniform1ui(program_.id(), program_.location("u_count"), count);
    glProgramUniform1ui(program_.id(), program_.location("u_seed"), options_.seed);
    program_.set("u_max_bounces", options_.max_bounces);
    program_.set("u_roulette_from", options_.roulette_from);
    program_.set("u_epsilon", epsilon_);
    lights.bind();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 10, nodes_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 11, tri_geom_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 12, tri_shade_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 13, materials_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 14, emitters_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 15, texel_data_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 16, work);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 17, sum_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 18, moments_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 20, truncated_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 21, directions_.id());
    glBindTextureUnit(24, layers_.id());
    for (int k = 0; k < paths; ++k) {
        glDispatchCompute((count + 63) / 64, 1, 1);
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    }
    paths_traced_ += std::uint64_t(count) * std::uint64_t(paths);
}

void GpuPathTracer::trace_all(const LightSet& lights, int paths, StageTimer* timer) {
    trace(lights, all_work_.id(), 0, static_cast<std::uint32_t>(texels_.size()), paths, timer);
}

void GpuPathTracer::upload_sums(const std::vector<float>& sums, const std::vector<float>& moments,
                                const std::vector<float>& directions) {
    const std::size_t n = texels_.size() * 4;
    if (sums.size() != n || moments.size() != n || directions.size() != n || n == 0) return;
    glNamedBufferSubData(sum_.id(), 0, GLsizeiptr(n * sizeof(float)), sums.data());
    glNamedBufferSubData(moments_.id(), 0, GLsizeiptr(n * sizeof(float)), moments.data());
    glNamedBufferSubData(directions_.id(), 0, GLsizeiptr(n * sizeof(float)), directions.data());
}

std::uint64_t GpuPathTracer::truncated_paths() const {
    GLuint n = 0;
    glGetNamedBufferSubData(truncated_.id(), 0, sizeof(n), &n);
    return n;
}

std::vector<TexelEstimate> GpuPathTracer::read_estimates() const {
    std::vector<glm::vec4> s(texels_.size()), m(texels_.size()), d(texels_.size());
    if (!texels_.empty()) {
        glGetNamedBufferSubData(sum_.id(), 0, GLsizeiptr(s.size() * sizeof(glm::vec4)), s.data());
        glGetNamedBufferSubData(moments_.id(), 0, GLsizeiptr(m.size() * sizeof(glm::vec4)), m.data());
        glGetNamedBufferSubData(directions_.id(), 0, GLsizeiptr(d.size() * sizeof(glm::vec4)), d.data());
    }
    std::vector<TexelEstimate> out(texels_.size());
    for (std::size_t i = 0; i < out.size(); ++i) {
        out[i].sum = glm::vec3(s[i]);
        out[i].paths = s[i].w;
        out[i].sum_y = m[i].x;
        out[i].sum_y2 = m[i].y;
        out[i].back = m[i].z;
        out[i].dropped = m[i].w;
        out[i].y_dir = glm::vec3(d[i]);
        out[i].y_dir_norm2 = d[i].w;
    }
    return out;
}

}  // namespace lc
