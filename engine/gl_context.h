// OpenGL 4.5 core contexts: EGL (surfaceless on Mesa, device platform on
// NVIDIA; the headless default), a GLFW window, or OSMesa as a fallback.
// Every context checks the GL version and limits the engine needs at creation
// and fails with a plain message naming what is missing.
#pragma once

#include <epoxy/gl.h>

#include <memory>
#include <string>
#include <string_view>

struct GLFWwindow;

namespace lc {

enum class GlBackend { Egl, Osmesa, Glfw };

// "egl" | "osmesa" | "glfw"; throws std::invalid_argument otherwise.
GlBackend parse_gl_backend(std::string_view name);
const char* to_string(GlBackend backend);

struct GlContextOptions {
    GlBackend backend = GlBackend::Egl;
    int width = 1280;          // window size (GLFW) or OSMesa buffer size
    int height = 720;
    bool visible = true;       // GLFW only
    std::string title = "lightcast";
#ifdef NDEBUG
    bool debug = false;        // debug context; GL errors abort when true
#else
    bool debug = true;
#endif
};

struct GlInfo {
    std::string vendor, renderer, version;
    int major = 0, minor = 0;
    int max_texture_size = 0;
    int max_3d_texture_size = 0;
    int max_compute_invocations = 0;
    int max_image_units = 0;
    bool khr_debug = false;
};

class GlContext {
public:
    // Creates the context, makes it current and checks capabilities.
    // Throws std::runtime_error naming what failed or what is missing.
    static std::unique_ptr<GlContext> create(const GlContextOptions& options = {});
    virtual ~GlContext() = default;

    virtual void make_current() = 0;
    virtual GLFWwindow* window() { return nullptr; }   // GLFW backend only
    GlBackend backend() const { return backend_; }
    const GlInfo& info() const { return info_; }
    std::string describe() const;   // "OpenGL 4.5 (Core Profile) Mesa ... on llvmpipe (egl)"

protected:
    explicit GlContext(GlBackend backend) : backend_(backend) {}
    void initialize(bool debug);    // called by create() once current

private:
    GlBackend backend_;
    GlInfo info_;
};

// Throws std::runtime_error listing every capability below the engine's needs.
void check_gl_capabilities(const GlInfo& info);

// Whether the current context's renderer is a software rasterizer (llvmpipe,
// softpipe, swrast, SwiftShader): the "GPU" is then the CPU.
bool software_gl_renderer();

}  // namespace lc
