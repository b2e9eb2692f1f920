#include "engine/gl_context.h"

#include "engine/log.h"

#include <epoxy/egl.h>
#include <GL/osmesa.h>
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <vector>

namespace lc {

GlBackend parse_gl_backend(std::string_view name) {
    if (name == "egl") return GlBackend::Egl;
    if (name == "osmesa") return GlBackend::Osmesa;
    if (name == "glfw") return GlBackend::Glfw;
    throw std::invalid_argument(cat("unknown GL backend '", name, "' (expected egl, osmesa or glfw)"));
}

const char* to_string(GlBackend backend) {
    switch (backend) {
        case GlBackend::Egl: return "egl";
        case GlBackend::Osmesa: return "osmesa";
        case GlBackend::Glfw: return "glfw";
    }
    return "?";
}

// Generated (osmesa_dispatch.cpp): route libepoxy's GL entry points to OSMesa
// and back.
void bind_epoxy_to_osmesa();
void restore_epoxy_dispatch();

namespace {

constexpr int kRequiredMajor = 4, kRequiredMinor = 5;

// ---------------------------------------------------------------- EGL
// Tries Mesa's surfaceless platform, then the device platform (NVIDIA
// headless), then the default display. Rendering goes to FBOs, so no surface.
class EglContext final : public GlContext {
public:
    explicit EglContext(const GlContextOptions& o) : GlContext(GlBackend::Egl) {
        display_ = open_display();
        if (!eglBindAPI(EGL_OPENGL_API)) throw std::runtime_error("EGL: eglBindAPI(EGL_OPENGL_API) failed");
        const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
        EGLConfig config = nullptr;
        EGLint count = 0;
        if (!eglChooseConfig(display_, config_attribs, &config, 1, &count) || count == 0) {
            // Surfaceless displays may expose configs without pbuffer support.
            const EGLint any[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
            if (!eglChooseConfig(display_, any, &config, 1, &count) || count == 0) config = nullptr;
        }
        std::vector<EGLint> attribs = {EGL_CONTEXT_MAJOR_VERSION, kRequiredMajor,
                                       EGL_CONTEXT_MINOR_VERSION, kRequiredMinor,
                                       EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT};
        if (o.debug) attribs.insert(attribs.end(), {EGL_CONTEXT_OPENGL_DEBUG, EGL_TRUE});
        // A GPU reset then shows in glGetGraphicsResetStatus (the server checks
        // it each frame) instead of as undefined behaviour; drivers without
        // robustness get a plain context.
        std::vector<EGLint> robust = attribs;
        robust.insert(robust.end(), {EGL_CONTEXT_OPENGL_RESET_NOTIFICATION_STRATEGY, EGL_LOSE_CONTEXT_ON_RESET});
        robust.push_back(EGL_NONE);
        attribs.push_back(EGL_NONE);
        context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, robust.data());
        if (context_ == EGL_NO_CONTEXT) context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, attribs.data());
        if (context_ == EGL_NO_CONTEXT)
            throw std::runtime_error(cat("EGL: cannot create an OpenGL ", kRequiredMajor, ".", kRequiredMinor,
                                         " core context (eglCreateContext error 0x", std::hex, eglGetError(), ")"));
        make_current();
        initialize(o.debug);
    }
    ~EglContext() override {
        eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
        // No eglTerminate: the display is shared by every context of the process.
    }
    void make_current() override {
        // Another API (OSMesa) may have taken Mesa's current dispatch while EGL
        // still thinks this context is current: rebind for real.
        if (eglGetCurrentContext() == context_) eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
            throw std::runtime_error(cat("EGL: eglMakeCurrent failed (0x", std::hex, eglGetError(), ")"));
    }

private:
    static EGLDisplay open_display() {
        const char* ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
        std::string client_ext = ext ? ext : "";
        auto has = [&](const char* e) { return client_ext.find(e) != std::string::npos; };
        auto try_init = [](EGLDisplay d) {
            EGLint major = 0, minor = 0;
            return d != EGL_NO_DISPLAY && eglInitialize(d, &major, &minor);
        };
        // LIGHTCAST_EGL_DEVICE=N: the N-th EGL device and nothing else (one
        // GPU per server process on a multi-GPU machine, docs/deploy.md).
        if (const char* want = std::getenv("LIGHTCAST_EGL_DEVICE"); want && *want) {
            char* end = nullptr;
            const long index = std::strtol(want, &end, 10);
            if (*end != 0 || index < 0 || index > 15)
                throw std::runtime_error(cat("LIGHTCAST_EGL_DEVICE=", want, ": expected a device number 0-15"));
            if (!has("EGL_EXT_platform_device") || !has("EGL_EXT_device_enumeration"))
                throw std::runtime_error("LIGHTCAST_EGL_DEVICE is set but this EGL cannot enumerate devices "
                                         "(no EGL_EXT_device_enumeration / EGL_EXT_platform_device)");
            EGLDeviceEXT devices[16];
            EGLint n = 0;
            if (!eglQueryDevicesEXT(16, devices, &n) || index >= n)
                throw std::runtime_error(cat("LIGHTCAST_EGL_DEVICE=", index, ": this machine has ", n, " EGL device(s) (0-",
                                             std::max(n - 1, 0), ")"));
            EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[index], nullptr);
            if (!try_init(d)) throw std::runtime_error(cat("LIGHTCAST_EGL_DEVICE=", index, ": eglInitialize failed on that device"));
            log_info("EGL: device ", index, " of ", n, " (LIGHTCAST_EGL_DEVICE)");
            return d;
        }
        if (has("EGL_MESA_platform_surfaceless")) {
            EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
            if (try_init(d)) return d;
        }
        if (has("EGL_EXT_platform_device") && has("EGL_EXT_device_enumeration")) {
            EGLDeviceEXT devices[16];
            EGLint n = 0;
            if (eglQueryDevicesEXT(16, devices, &n))
                for (EGLint i = 0; i < n; ++i) {
                    EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
                    if (try_init(d)) return d;
                }
        }
        EGLDisplay d = eglGetDisplay(EGL_DEFAULT_DISPLAY);
        if (try_init(d)) return d;
        throw std::runtime_error(
            "EGL: no display could be initialized (tried surfaceless, device and default platforms); "
            "on Debian install libegl-mesa0 and libgl1-mesa-dri, or use --gl osmesa");
    }

    EGLDisplay display_ = EGL_NO_DISPLAY;
    EGLContext context_ = EGL_NO_CONTEXT;
};

// ---------------------------------------------------------------- OSMesa
class OsmesaContext final : public GlContext {
public:
    explicit OsmesaContext(const GlContextOptions& o)
        : GlContext(GlBackend::Osmesa), width_(o.width), height_(o.height),
          buffer_(static_cast<std::size_t>(o.width) * o.height * 4) {
        const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24,
                               OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                               OSMESA_CONTEXT_MAJOR_VERSION, kRequiredMajor,
                               OSMESA_CONTEXT_MINOR_VERSION, kRequiredMinor, 0};
        context_ = OSMesaCreateContextAttribs(attribs, nullptr);
        if (!context_) throw std::runtime_error("OSMesa: cannot create an OpenGL 4.5 core context");
        make_current();
        // libepoxy resolves through GLX or EGL only; route it to OSMesa while
        // this context lives (process-wide: one OSMesa context at a time).
        bind_epoxy_to_osmesa();
        try {
            initialize(o.debug);
        } catch (...) {
            OSMesaDestroyContext(context_);
            restore_epoxy_dispatch();
            throw;
        }
    }
    ~OsmesaContext() override {
        OSMesaDestroyContext(context_);
        restore_epoxy_dispatch();
    }
    void make_current() override {
        if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_))
            throw std::runtime_error("OSMesa: OSMesaMakeCurrent failed");
    }

private:
    OSMesaContext context_ = nullptr;
    int width_, height_;
    std::vector<unsigned char> buffer_;
};

// ---------------------------------------------------------------- GLFW
class GlfwContext final : public GlContext {
public:
    explicit GlfwContext(const GlContextOptions& o) : GlContext(GlBackend::Glfw) {
        glfwSetErrorCallback([](int code, const char* text) { log_warn("GLFW (", code, "): ", text); });
        if (!glfwInit())
            throw std::runtime_error("GLFW: glfwInit failed (no display? run under xvfb-run, or use --gl egl)");
        glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, kRequiredMajor);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, kRequiredMinor);
        glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
        glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
        glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, o.debug ? GLFW_TRUE : GLFW_FALSE);
        glfwWindowHint(GLFW_VISIBLE, o.visible ? GLFW_TRUE : GLFW_FALSE);
        window_ = glfwCreateWindow(o.width, o.height, o.title.c_str(), nullptr, nullptr);
        if (!window_) {
            glfwTerminate();
            throw std::runtime_error("GLFW: cannot open a window with an OpenGL 4.5 core context");
        }
        make_current();
        initialize(o.debug);
    }
    ~GlfwContext() override {
        glfwDestroyWindow(window_);
        glfwTerminate();
    }
    void make_current() override { glfwMakeContextCurrent(window_); }
    GLFWwindow* window() override { return window_; }

private:
    GLFWwindow* window_ = nullptr;
};

const char* debug_type_name(GLenum type) {
    switch (type) {
        case GL_DEBUG_TYPE_ERROR: return "error";
        case GL_DEBUG_TYPE_DEPRECATED_BEHAVIOR: return "deprecated";
        case GL_DEBUG_TYPE_UNDEFINED_BEHAVIOR: return "undefined behaviour";
        case GL_DEBUG_TYPE_PORTABILITY: return "portability";
        case GL_DEBUG_TYPE_PERFORMANCE: return "performance";
        default: return "other";
    }
}

void GLAPIENTRY on_gl_debug_message(GLenum, GLenum type, GLuint id, GLenum severity, GLsizei,
                                    const GLchar* message, const void* user) {
    const bool fatal = user != nullptr && type == GL_DEBUG_TYPE_ERROR;
    const std::string text = cat("GL ", debug_type_name(type), " [", id, "]: ", message);
    if (fatal) {
        log_error(text, " (fatal in debug builds)");
        std::abort();
    }
    if (type == GL_DEBUG_TYPE_ERROR || severity == GL_DEBUG_SEVERITY_HIGH) log_warn(text);
    else if (severity == GL_DEBUG_SEVERITY_NOTIFICATION) log_debug(text);
    else log_info(text);
}

int get_int(GLenum name) {
    GLint v = 0;
    glGetIntegerv(name, &v);
    return v;
}

}  // namespace

std::unique_ptr<GlContext> GlContext::create(const GlContextOptions& options) {
    switch (options.backend) {
        case GlBackend::Egl: return std::make_unique<EglContext>(options);
        case GlBackend::Osmesa: return std::make_unique<OsmesaContext>(options);
        case GlBackend::Glfw: return std::make_unique<GlfwContext>(options);
    }
    throw std::invalid_argument("unknown GL backend");
}

void GlContext::initialize(bool debug) {
    GlInfo& i = info_;
    auto str = [](GLenum e) { auto s = glGetString(e); return std::string(s ? reinterpret_cast<const char*>(s) : "?"); };
    i.vendor = str(GL_VENDOR);
    i.renderer = str(GL_RENDERER);
    i.version = str(GL_VERSION);
    i.major = get_int(GL_MAJOR_VERSION);
    i.minor = get_int(GL_MINOR_VERSION);
    i.max_texture_size = get_int(GL_MAX_TEXTURE_SIZE);
    i.max_3d_texture_size = get_int(GL_MAX_3D_TEXTURE_SIZE);
    i.max_compute_invocations = i.major * 10 + i.minor >= 43 ? get_int(GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS) : 0;
    i.max_image_units = get_int(GL_MAX_IMAGE_UNITS);
    i.khr_debug = epoxy_has_gl_extension("GL_KHR_debug") || i.major * 10 + i.minor >= 43;
    check_gl_capabilities(i);
    if (i.khr_debug) {
        glEnable(GL_DEBUG_OUTPUT);
        glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
        // The user pointer marks debug builds: there GL errors abort.
        glDebugMessageCallback(on_gl_debug_message, debug ? this : nullptr);
    }
    log_debug("GL: ", describe());
}

std::string GlContext::describe() const {
    GLint strategy = GL_NO_RESET_NOTIFICATION;
    glGetIntegerv(GL_RESET_NOTIFICATION_STRATEGY, &strategy);
    return cat(info_.version, " on ", info_.renderer, " (", to_string(backend_),
               strategy == GL_LOSE_CONTEXT_ON_RESET ? ", reports GPU resets" : "", ")");
}

void check_gl_capabilities(const GlInfo& i) {
    std::string missing;
    auto need = [&](bool ok, const std::string& what) { if (!ok) missing += "\n  - " + what; };
    need(i.major * 10 + i.minor >= kRequiredMajor * 10 + kRequiredMinor,
         cat("OpenGL 4.5 core (have ", i.major, ".", i.minor, ")"));
    need(i.max_texture_size >= 4096, cat("GL_MAX_TEXTURE_SIZE >= 4096 (have ", i.max_texture_size, ")"));
    need(i.max_3d_texture_size >= 256, cat("GL_MAX_3D_TEXTURE_SIZE >= 256 (have ", i.max_3d_texture_size, ")"));
    need(i.max_compute_invocations >= 256,
         cat("compute shaders with >= 256 invocations per work group (have ", i.max_compute_invocations, ")"));
    need(i.max_image_units >= 8, cat("GL_MAX_IMAGE_UNITS >= 8 (have ", i.max_image_units, ")"));
    if (!missing.empty())
        throw std::runtime_error(cat("the GL context '", i.renderer, "' (", i.version,
                                     ") lacks what lightcast needs:", missing));
}

bool software_gl_renderer() {
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const std::string name = renderer ? renderer : "";
    for (const char* software : {"llvmpipe", "softpipe", "swrast", "SwiftShader"})
        if (name.find(software) != std::string::npos) return true;
    return false;
}

}  // namespace lc
