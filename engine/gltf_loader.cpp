// glTF 2.0 → lc::Scene through tinygltf, with the validation tinygltf leaves
// to its users: index ranges, accessor bounds, node graph shape, finite data.
#include "engine/scene_loader.h"

#include "engine/log.h"
#include "engine/mesh_cleanup.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <stb/stb_image.h>
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>

namespace lc {
namespace {

namespace tg = tinygltf;

// Decodes images with stb_image into 8-bit RGBA. A texture that cannot be
// decoded is not fatal: the material falls back to its factor.
bool decode_image(tg::Image* image, const int index, std::string*, std::string* warn, int, int,
                  const unsigned char* bytes, int size, void*) {
    int w = 0, h = 0, comp = 0;
    unsigned char* pixels = stbi_load_from_memory(bytes, size, &w, &h, &comp, 4);
    if (!pixels) {
        if (warn) *warn += cat("image ", index, " ('", image->name, image->uri, "'): cannot decode (",
                               stbi_failure_reason(), "); using the material's factor\n");
        return true;
    }
    image->width = w;
    image->height = h;
    image->component = 4;
    image->bits = 8;
    image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    image->image.assign(pixels, pixels + static_cast<std::size_t>(w) * h * 4);
    stbi_image_free(pixels);
    return true;
}

class GltfReader {
public:
    GltfReader(std::filesystem::path path, LoadReport& report) : path_(std::move(path)), report_(report) {}
    // From bytes already in memory (`path` names it in messages; external
    // URIs resolve against `base_dir`).
    GltfReader(std::span<const std::uint8_t> bytes, std::filesystem::path path, std::filesystem::path base_dir,
               LoadReport& report)
        : path_(std::move(path)), report_(report), bytes_(bytes), base_dir_(std::move(base_dir)), in_memory_(true) {}

    Scene read() {
        parse_file();
        Scene scene;
        scene.source = path_.string();
        read_images(scene);
        read_materials(scene);
        read_lights();
        walk_nodes(scene);
        if (scene.triangle_count() == 0) fail("the scene has no triangles to draw");
        return scene;
    }

private:
    [[noreturn]] void fail(const std::string& what) const { throw SceneError(cat(path_.string(), ": ", what)); }
    void warn(const std::string& what) { report_.warnings.push_back(cat(path_.string(), ": ", what)); }

    void parse_file() {
        std::error_code ec;
        if (!in_memory_ && !std::filesystem::is_regular_file(path_, ec)) fail("no such file");
        tg::TinyGLTF loader;
        loader.SetImageLoader(decode_image, nullptr);
        std::string err, warnings;
        bool ok = false;
        if (in_memory_) {
            // tinygltf takes 32-bit sizes.
            if (bytes_.size() > 0xffffffffu) fail("file over 4 GiB");
            const auto size = static_cast<unsigned int>(bytes_.size());
            if (is_binary_gltf())
                ok = loader.LoadBinaryFromMemory(&model_, &err, &warnings, bytes_.data(), size, base_dir_.string());
            else
                ok = loader.LoadASCIIFromString(&model_, &err, &warnings, reinterpret_cast<const char*>(bytes_.data()),
                                                size, base_dir_.string());
        } else if (is_binary_gltf()) {
            ok = loader.LoadBinaryFromFile(&model_, &err, &warnings, path_.string());
        } else {
            ok = loader.LoadASCIIFromFile(&model_, &err, &warnings, path_.string());
        }
        for (std::size_t start = 0; start < warnings.size();) {
            std::size_t end = warnings.find('\n', start);
            if (end == std::string::npos) end = warnings.size();
            if (end > start) warn(warnings.substr(start, end - start));
            start = end + 1;
        }
        if (!ok) {
            while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
            fail(cat("not a readable glTF 2.0 file: ", err.empty() ? "parse error" : err));
        }
    }

    bool is_binary_gltf() const {
        if (in_memory_) return bytes_.size() >= 4 && std::memcmp(bytes_.data(), "glTF", 4) == 0;
        std::ifstream in(path_, std::ios::binary);
        char magic[4] = {};
        in.read(magic, 4);
        return in.gcount() == 4 && std::memcmp(magic, "glTF", 4) == 0;
    }

    // ------------------------------------------------------------ images, materials
    void read_images(Scene& scene) {
        for (std::size_t i = 0; i < model_.images.size(); ++i) {
            const tg::Image& src = model_.images[i];
            Image img;
            img.name = src.name.empty() ? src.uri : src.name;
            if (src.image.empty() || src.width <= 0 || src.height <= 0) {
                warn(cat("image ", i, " ('", img.name, "'): missing or unreadable; using the material's factor"));
            } else {
                img.width = src.width;
                img.height = src.height;
                img.rgba = src.image;
            }
            scene.images.push_back(std::move(img));
        }
    }

    int image_of_texture(int texture, const std::string& where) {
        if (texture < 0) return -1;
        if (texture >= static_cast<int>(model_.textures.size())) {
            warn(cat(where, ": texture ", texture, " does not exist; ignored"));
            return -1;
        }
        const int source = model_.textures[texture].source;
        if (source < 0 || source >= static_cast<int>(model_.images.size())) {
            warn(cat(where, ": texture ", texture, " has no valid image; ignored"));
            return -1;
        }
        if (model_.images[source].image.empty()) return -1;
        return source;
    }

    void read_materials(Scene& scene) {
        for (std::size_t i = 0; i < model_.materials.size(); ++i) {
            const tg::Material& src = model_.materials[i];
            const std::string where = cat("material ", i, " ('", src.name, "')");
            Material m;
            m.name = src.name;
            const auto& pbr = src.pbrMetallicRoughness;
            if (pbr.baseColorFactor.size() == 4)
                m.base_color = glm::vec4(pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2],
                                         pbr.baseColorFactor[3]);
            m.base_color_image = image_of_texture(pbr.baseColorTexture.index, where);
            if (m.base_color_image >= 0 && pbr.baseColorTexture.texCoord != 0)
                warn(cat(where, ": base colour texture uses TEXCOORD_", pbr.baseColorTexture.texCoord,
                         "; lightcast reads it with TEXCOORD_0"));
            m.metallic = static_cast<float>(pbr.metallicFactor);
            m.roughness = static_cast<float>(pbr.roughnessFactor);
            if (src.emissiveFactor.size() == 3)
                m.emissive = glm::vec3(src.emissiveFactor[0], src.emissiveFactor[1], src.emissiveFactor[2]);
            auto strength = src.extensions.find("KHR_materials_emissive_strength");
            if (strength != src.extensions.end() && strength->second.Has("emissiveStrength"))
                m.emissive_strength = static_cast<float>(strength->second.Get("emissiveStrength").GetNumberAsDouble());
            if (src.alphaMode == "MASK") m.alpha_mode = AlphaMode::Mask;
            else if (src.alphaMode == "BLEND") m.alpha_mode = AlphaMode::Blend;
            m.alpha_cutoff = static_cast<float>(src.alphaCutoff);
            m.double_sided = src.doubleSided;
            if (!all_finite(m)) fail(cat(where, ": non-finite factor"));
            m.base_color = glm::clamp(m.base_color, 0.0f, 1.0f);
            m.metallic = glm::clamp(m.metallic, 0.0f, 1.0f);
            m.roughness = glm::clamp(m.roughness, 0.0f, 1.0f);
            m.emissive = glm::max(m.emissive, 0.0f);
            m.emissive_strength = std::max(m.emissive_strength, 0.0f);
            scene.materials.push_back(std::move(m));
        }
        default_material_ = static_cast<int>(scene.materials.size());
        Material fallback;
        fallback.name = "lightcast-default";
        fallback.base_color = glm::vec4(0.8f, 0.8f, 0.8f, 1.0f);
        scene.materials.push_back(fallback);
    }

    static bool all_finite(const Material& m) {
        auto ok = [](float v) { return std::isfinite(v); };
        return ok(m.base_color.r) && ok(m.base_color.g) && ok(m.base_color.b) && ok(m.base_color.a) &&
               ok(m.metallic) && ok(m.roughness) && ok(m.emissive.r) && ok(m.emissive.g) && ok(m.emissive.b) &&
               ok(m.emissive_strength) && ok(m.alpha_cutoff);
    }

    // ------------------------------------------------------------ lights
    void read_lights() {
        for (std::size_t i = 0; i < model_.lights.size(); ++i) {
            const tg::Light& src = model_.lights[i];
            Light l;
            l.name = src.name;
            if (src.type == "directional") l.type = LightType::Directional;
            else if (src.type == "point") l.type = LightType::Point;
            else if (src.type == "spot") l.type = LightType::Spot;
            else fail(cat("KHR_lights_punctual light ", i, ": unknown type '", src.type, "'"));
            if (src.color.size() == 3) l.color = glm::vec3(src.color[0], src.color[1], src.color[2]);
            l.intensity = static_cast<float>(src.intensity);
            l.range = static_cast<float>(src.range);
            l.inner_cone = static_cast<float>(src.spot.innerConeAngle);
            l.outer_cone = static_cast<float>(src.spot.outerConeAngle);
            if (!std::isfinite(l.intensity) || l.intensity < 0.0f || !std::isfinite(l.color.r + l.color.g + l.color.b))
                fail(cat("KHR_lights_punctual light ", i, ": intensity and colour must be finite and >= 0"));
            l.outer_cone = glm::clamp(l.outer_cone, 1e-3f, glm::half_pi<float>());
            l.inner_cone = glm::clamp(l.inner_cone, 0.0f, l.outer_cone);
            lights_.push_back(l);
        }
    }

    // ------------------------------------------------------------ node graph
    void walk_nodes(Scene& scene) {
        const int n = static_cast<int>(model_.nodes.size());
        // glTF requires a forest: every node has at most one parent. Checking it
        // up front also rules out cycles and the exponential blow-up of DAGs.
        std::vector<int> parent(n, -1);
        for (int i = 0; i < n; ++i)
            for (int c : model_.nodes[i].children) {
                if (c < 0 || c >= n) fail(cat("node ", i, ": child ", c, " does not exist"));
                if (c == i) fail(cat("node ", i, ": recursive node graph (node is its own child)"));
                if (parent[c] >= 0)
                    fail(cat("node ", c, ": has two parents (nodes ", parent[c], " and ", i,
                             "); glTF node graphs must be trees"));
                parent[c] = i;
            }
        // With one parent per node, a cycle shows as a walk up the parents that
        // meets itself. walk_of: -1 unseen, -2 known to reach a root, else the
        // start of the walk in progress; each node is walked once: O(nodes).
        std::vector<int> walk_of(n, -1);
        for (int i = 0; i < n; ++i)
            for (int p = i; p >= 0 && walk_of[p] != -2; p = parent[p]) {
                if (walk_of[p] == i) fail(cat("node ", p, ": recursive node graph (the node is its own ancestor)"));
                walk_of[p] = i;
                if (parent[p] < 0 || walk_of[parent[p]] == -2) {
                    for (int q = i; q >= 0 && walk_of[q] == i; q = parent[q]) walk_of[q] = -2;  // done: acyclic
                    break;
                }
            }
        std::vector<int> roots;
        if (!model_.scenes.empty()) {
            int s = model_.defaultScene >= 0 ? model_.defaultScene : 0;
            if (s >= static_cast<int>(model_.scenes.size())) fail(cat("scene ", s, " does not exist"));
            roots = model_.scenes[s].nodes;
            for (int r : roots)
                if (r < 0 || r >= n) fail(cat("scene ", s, ": node ", r, " does not exist"));
        } else {
            for (int i = 0; i < n; ++i)
                if (parent[i] < 0) roots.push_back(i);
        }
        std::vector<char> visited(n, 0);
        for (int r : roots) {
            if (parent[r] >= 0) fail(cat("node ", r, ": listed as a scene root but is a child of node ", parent[r]));
            walk(scene, r, glm::dmat4(1.0), visited);
        }
        for (int i = 0; i < n && roots.empty() == false; ++i)
            if (!visited[i] && parent[i] < 0 && model_.nodes[i].mesh >= 0 &&
                std::find(roots.begin(), roots.end(), i) == roots.end())
                log_debug(path_.string(), ": node ", i, " is not in the default scene; not loaded");
    }

    void walk(Scene& scene, int index, const glm::dmat4& parent_to_world, std::vector<char>& visited) {
        // Each node is reached once in a forest; a revisit means a cycle that
        // the parent check could not see (a root inside its own subtree).
        if (visited[index]) fail(cat("node ", index, ": recursive node graph"));
        visited[index] = 1;
        const tg::Node& node = model_.nodes[index];
        const glm::dmat4 world = parent_to_world * local_transform(node, index);
        if (node.mesh >= 0) {
            if (node.mesh >= static_cast<int>(model_.meshes.size()))
                fail(cat("node ", index, ": mesh ", node.mesh, " does not exist"));
            read_mesh(scene, node, node.mesh, world);
        }
        if (node.camera >= 0) read_camera(scene, node, index, world);
        auto ext = node.extensions.find("KHR_lights_punctual");
        if (ext != node.extensions.end() && ext->second.Has("light")) {
            // Not GetNumberAsInt: it casts any double to int, undefined beyond
            // int's range (found by tests/fuzz/fuzz_gltf).
            const tg::Value& light = ext->second.Get("light");
            const double wanted = light.IsNumber() ? light.GetNumberAsDouble() : -1.0;
            const int li = wanted >= 0.0 && wanted < static_cast<double>(lights_.size()) && wanted == std::floor(wanted)
                               ? static_cast<int>(wanted)
                               : -1;
            if (li < 0)
                fail(cat("node ", index, ": KHR_lights_punctual light ",
                         light.IsNumber() ? cat(wanted) : std::string("(not a number)"), " does not exist"));
            Light l = lights_[li];
            l.position = glm::vec3(world * glm::dvec4(0, 0, 0, 1));
            l.direction = glm::normalize(glm::vec3(world * glm::dvec4(0, 0, -1, 0)));
            if (l.name.empty()) l.name = node.name;
            if (!std::isfinite(l.position.x + l.position.y + l.position.z + l.direction.x + l.direction.y + l.direction.z))
                fail(cat("node ", index, ": light transform is not finite"));
            scene.lights.push_back(l);
        }
        for (int c : node.children) walk(scene, c, world, visited);
    }

    glm::dmat4 local_transform(const tg::Node& node, int index) const {
        if (node.matrix.size() == 16) {
            glm::dmat4 m = glm::make_mat4(node.matrix.data());
            for (double v : node.matrix)
                if (!std::isfinite(v)) fail(cat("node ", index, ": matrix is not finite"));
            return m;
        }
        glm::dmat4 m(1.0);
        auto check = [&](const std::vector<double>& v, std::size_t size, const char* what) {
            if (v.empty()) return false;
            if (v.size() != size) fail(cat("node ", index, ": ", what, " must have ", size, " numbers"));
            for (double x : v)
                if (!std::isfinite(x)) fail(cat("node ", index, ": ", what, " is not finite"));
            return true;
        };
        if (check(node.translation, 3, "translation"))
            m = glm::translate(m, glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
        if (check(node.rotation, 4, "rotation")) {
            glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
            if (glm::length(q) < 1e-12) fail(cat("node ", index, ": rotation quaternion is zero"));
            m *= glm::mat4_cast(glm::normalize(q));
        }
        if (check(node.scale, 3, "scale")) m = glm::scale(m, glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
        return m;
    }

    void read_camera(Scene& scene, const tg::Node& node, int index, const glm::dmat4& world) {
        if (node.camera >= static_cast<int>(model_.cameras.size()))
            fail(cat("node ", index, ": camera ", node.camera, " does not exist"));
        const tg::Camera& src = model_.cameras[node.camera];
        if (src.type != "perspective") {
            warn(cat("camera ", node.camera, ": only perspective cameras are used; '", src.type, "' skipped"));
            return;
        }
        Camera c;
        c.name = src.name.empty() ? node.name : src.name;
        c.position = glm::vec3(world * glm::dvec4(0, 0, 0, 1));
        c.forward = glm::normalize(glm::vec3(world * glm::dvec4(0, 0, -1, 0)));
        glm::vec3 up = glm::vec3(world * glm::dvec4(0, 1, 0, 0));
        c.up = glm::normalize(up - glm::dot(up, c.forward) * c.forward);
        c.yfov = static_cast<float>(src.perspective.yfov);
        c.znear = static_cast<float>(src.perspective.znear);
        c.zfar = static_cast<float>(src.perspective.zfar);
        if (!(c.yfov > 0.0f && c.yfov < glm::pi<float>()) || !(c.znear > 0.0f) ||
            !std::isfinite(c.position.x + c.position.y + c.position.z + c.forward.x + c.forward.y + c.forward.z +
                           c.up.x + c.up.y + c.up.z))
            fail(cat("camera ", node.camera, ": invalid perspective (yfov in (0, pi), znear > 0, finite transform)"));
        scene.cameras.push_back(c);
    }

    // ------------------------------------------------------------ meshes
    void read_mesh(Scene& scene, const tg::Node& node, int mesh_index, const glm::dmat4& world) {
        const tg::Mesh& src = model_.meshes[mesh_index];
        const glm::mat3 linear = glm::mat3(world);
        const glm::mat3 normal_matrix = glm::transpose(glm::inverse(linear));
        const bool mirrored = glm::determinant(linear) < 0.0f;
        for (std::size_t p = 0; p < src.primitives.size(); ++p) {
            const tg::Primitive& prim = src.primitives[p];
            const std::string where = cat("mesh ", mesh_index, " ('", src.name, "') primitive ", p);
            if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
                prim.mode != TINYGLTF_MODE_TRIANGLE_FAN) {
                warn(cat(where, ": mode ", prim.mode, " is not triangles; skipped"));
                continue;
            }
            auto pos = prim.attributes.find("POSITION");
            if (pos == prim.attributes.end()) fail(cat(where, ": no POSITION attribute"));
            Mesh m;
            m.name = cat(node.name.empty() ? "node" : node.name, "/", src.name.empty() ? "mesh" : src.name, "#", p);
            m.positions = read_vec<3>(pos->second, where + " POSITION");
            const std::size_t count = m.positions.size();
            bool had_normals = false;
            if (auto it = prim.attributes.find("NORMAL"); it != prim.attributes.end()) {
                m.normals = read_vec<3>(it->second, where + " NORMAL");
                had_normals = require_count(m.normals.size(), count, where + " NORMAL");
            }
            if (auto it = prim.attributes.find("TEXCOORD_0"); it != prim.attributes.end()) {
                m.uv0 = read_vec<2>(it->second, where + " TEXCOORD_0");
                if (!require_count(m.uv0.size(), count, where + " TEXCOORD_0")) m.uv0.clear();
            }
            if (auto it = prim.attributes.find("TEXCOORD_1"); it != prim.attributes.end()) {
                m.uv1 = read_vec<2>(it->second, where + " TEXCOORD_1");
                if (!require_count(m.uv1.size(), count, where + " TEXCOORD_1")) m.uv1.clear();
            }
            scrub_non_finite_uvs(m, where);
            m.indices = read_triangle_indices(prim, count, where);
            if (prim.material >= static_cast<int>(model_.materials.size()))
                fail(cat(where, ": material ", prim.material, " does not exist"));
            m.material = prim.material >= 0 ? prim.material : default_material_;

            for (glm::vec3& v : m.positions) v = glm::vec3(world * glm::dvec4(v, 1.0));
            for (glm::vec3& n : m.normals) n = normal_matrix * n;
            if (mirrored)  // keep counter-clockwise front faces after a mirroring transform
                for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) std::swap(m.indices[t + 1], m.indices[t + 2]);

            const CleanupResult r = cleanup_mesh(m, had_normals);
            if (r.non_finite) warn(cat(where, ": ", r.non_finite, " triangle(s) with NaN/Inf positions dropped"));
            if (r.degenerate) log_debug(path_.string(), ": ", where, ": ", r.degenerate, " degenerate triangle(s) dropped");
            degenerate_total_ += r.degenerate;
            report_.dropped_triangles += r.non_finite + r.degenerate;
            if (m.indices.empty()) {
                warn(cat(where, ": no drawable triangles left; skipped"));
                continue;
            }
            scene.meshes.push_back(std::move(m));
        }
    }

    bool require_count(std::size_t got, std::size_t want, const std::string& where) {
        if (got == want) return true;
        warn(cat(where, ": has ", got, " values for ", want, " vertices; ignored"));
        return false;
    }

    void scrub_non_finite_uvs(Mesh& m, const std::string& where) {
        for (auto* uv : {&m.uv0, &m.uv1})
            for (glm::vec2& t : *uv)
                if (!std::isfinite(t.x) || !std::isfinite(t.y)) {
                    warn(cat(where, ": non-finite texture coordinates; that set is ignored"));
                    uv->clear();
                    break;
                }
    }

    // Where one accessor's elements lie, after checking they are inside both
    // the buffer view and the buffer.
    struct AccessorView {
        const unsigned char* data = nullptr;
        std::size_t stride = 0, count = 0;
        int component_type = 0, components = 0;
        bool normalized = false;
    };

    AccessorView view_of(int accessor_index, const std::string& where) const {
        if (accessor_index < 0 || accessor_index >= static_cast<int>(model_.accessors.size()))
            fail(cat(where, ": accessor ", accessor_index, " does not exist"));
        const tg::Accessor& acc = model_.accessors[accessor_index];
        const std::string name = cat(where, ": accessor ", accessor_index);
        if (acc.sparse.isSparse) fail(name + ": sparse accessors are not supported");
        if (acc.bufferView < 0 || acc.bufferView >= static_cast<int>(model_.bufferViews.size()))
            fail(cat(name, ": buffer view ", acc.bufferView, " does not exist"));
        const tg::BufferView& bv = model_.bufferViews[acc.bufferView];
        if (bv.buffer < 0 || bv.buffer >= static_cast<int>(model_.buffers.size()))
            fail(cat(name, ": buffer ", bv.buffer, " does not exist"));
        const tg::Buffer& buf = model_.buffers[bv.buffer];
        const int csize = tg::GetComponentSizeInBytes(acc.componentType);
        const int ncomp = tg::GetNumComponentsInType(acc.type);
        if (csize <= 0 || ncomp <= 0) fail(name + ": invalid component type or type");
        const std::size_t elem = static_cast<std::size_t>(csize) * ncomp;
        const std::size_t stride = bv.byteStride ? bv.byteStride : elem;
        if (stride < elem) fail(cat(name, ": byteStride ", stride, " is smaller than an element (", elem, " bytes)"));
        if (bv.byteOffset + bv.byteLength > buf.data.size())
            fail(cat(name, ": buffer view ", acc.bufferView, " (", bv.byteOffset, "+", bv.byteLength,
                     " bytes) runs past buffer ", bv.buffer, " (", buf.data.size(), " bytes)"));
        if (acc.count > 0 &&
            acc.byteOffset + stride * (acc.count - 1) + elem > bv.byteLength)
            fail(cat(name, ": ", acc.count, " elements from offset ", acc.byteOffset, " run past buffer view ",
                     acc.bufferView, " (", bv.byteLength, " bytes)"));
        AccessorView v;
        v.data = buf.data.data() + bv.byteOffset + acc.byteOffset;
        v.stride = stride;
        v.count = acc.count;
        v.component_type = acc.componentType;
        v.components = ncomp;
        v.normalized = acc.normalized;
        return v;
    }

    static float component_as_float(const unsigned char* p, int type, bool normalized) {
        switch (type) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); return f; }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0f : p[0];
            case TINYGLTF_COMPONENT_TYPE_BYTE: { auto v = static_cast<std::int8_t>(p[0]); return normalized ? std::max(v / 127.0f, -1.0f) : v; }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { std::uint16_t v; std::memcpy(&v, p, 2); return normalized ? v / 65535.0f : v; }
            case TINYGLTF_COMPONENT_TYPE_SHORT: { std::int16_t v; std::memcpy(&v, p, 2); return normalized ? std::max(v / 32767.0f, -1.0f) : v; }
            default: return 0.0f;
        }
    }

    template <int N>
    std::vector<glm::vec<N, float>> read_vec(int accessor_index, const std::string& where) const {
        const AccessorView v = view_of(accessor_index, where);
        if (v.components != N) fail(cat(where, ": accessor ", accessor_index, " must be VEC", N));
        if (v.component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT || v.component_type == TINYGLTF_COMPONENT_TYPE_DOUBLE)
            fail(cat(where, ": accessor ", accessor_index, " has an unsupported component type"));
        const int csize = tg::GetComponentSizeInBytes(v.component_type);
        std::vector<glm::vec<N, float>> out(v.count);
        for (std::size_t i = 0; i < v.count; ++i)
            for (int c = 0; c < N; ++c)
                out[i][c] = component_as_float(v.data + i * v.stride + c * csize, v.component_type, v.normalized);
        return out;
    }

    std::vector<std::uint32_t> read_triangle_indices(const tg::Primitive& prim, std::size_t vertex_count,
                                                     const std::string& where) const {
        std::vector<std::uint32_t> raw;
        if (prim.indices < 0) {
            raw.resize(vertex_count);
            for (std::size_t i = 0; i < vertex_count; ++i) raw[i] = static_cast<std::uint32_t>(i);
        } else {
            const AccessorView v = view_of(prim.indices, where + " indices");
            if (v.components != 1) fail(cat(where, ": index accessor ", prim.indices, " must be SCALAR"));
            raw.resize(v.count);
            for (std::size_t i = 0; i < v.count; ++i) {
                const unsigned char* p = v.data + i * v.stride;
                switch (v.component_type) {
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: raw[i] = p[0]; break;
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { std::uint16_t s; std::memcpy(&s, p, 2); raw[i] = s; break; }
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: std::memcpy(&raw[i], p, 4); break;
                    default: fail(cat(where, ": index accessor ", prim.indices, " must be unsigned byte, short or int"));
                }
                if (raw[i] >= vertex_count)
                    fail(cat(where, ": index ", raw[i], " at position ", i, " of accessor ", prim.indices,
                             " is out of range (", vertex_count, " vertices)"));
            }
        }
        return to_triangle_list(raw, prim.mode);
    }

    static std::vector<std::uint32_t> to_triangle_list(const std::vector<std::uint32_t>& raw, int mode) {
        if (mode == TINYGLTF_MODE_TRIANGLES) {
            std::vector<std::uint32_t> out(raw.begin(), raw.begin() + raw.size() / 3 * 3);
            return out;
        }
        std::vector<std::uint32_t> out;
        for (std::size_t i = 2; i < raw.size(); ++i) {
            if (mode == TINYGLTF_MODE_TRIANGLE_FAN) out.insert(out.end(), {raw[0], raw[i - 1], raw[i]});
            else if (i % 2 == 0) out.insert(out.end(), {raw[i - 2], raw[i - 1], raw[i]});
            else out.insert(out.end(), {raw[i - 1], raw[i - 2], raw[i]});
        }
        return out;
    }

    std::filesystem::path path_;
    LoadReport& report_;
    std::span<const std::uint8_t> bytes_;
    std::filesystem::path base_dir_;
    bool in_memory_ = false;
    tg::Model model_;
    std::vector<Light> lights_;
    int default_material_ = 0;
    std::size_t degenerate_total_ = 0;

public:
    std::size_t degenerate_total() const { return degenerate_total_; }
};

}  // namespace

namespace {

Scene read_scene(GltfReader& reader, const std::filesystem::path& name, LoadReport& r) {
    Scene scene = reader.read();
    if (reader.degenerate_total())
        r.warnings.push_back(cat(name.string(), ": ", reader.degenerate_total(), " degenerate triangle(s) dropped"));
    return scene;
}

}  // namespace

Scene load_gltf(const std::filesystem::path& path, LoadReport* report) {
    LoadReport local;
    LoadReport& r = report ? *report : local;
    GltfReader reader(path, r);
    return read_scene(reader, path, r);
}

Scene load_gltf_from_memory(std::span<const std::uint8_t> bytes, const std::filesystem::path& name,
                            const std::filesystem::path& base_dir, LoadReport* report) {
    LoadReport local;
    LoadReport& r = report ? *report : local;
    GltfReader reader(bytes, name, base_dir, r);
    return read_scene(reader, name, r);
}

Scene load_scene(std::string_view spec, LoadReport* report) {
    constexpr std::string_view kBuiltin = "builtin:";
    if (spec.substr(0, kBuiltin.size()) == kBuiltin) return make_builtin_scene(spec.substr(kBuiltin.size()));
    LoadReport local;
    LoadReport& r = report ? *report : local;
    const std::size_t before = r.warnings.size();
    Scene scene = load_gltf(std::filesystem::path(spec), &r);
    for (std::size_t i = before; i < r.warnings.size(); ++i) log_warn(r.warnings[i]);
    return scene;
}

}  // namespace lc
