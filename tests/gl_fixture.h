// One headless EGL context per test process (llvmpipe here), made current
// before each GL test.
#pragma once

#include "engine/gl_context.h"

#include <memory>

namespace lc::test {

inline GlContext& gl_context() {
    static std::unique_ptr<GlContext> context = [] {
        GlContextOptions o;
        o.backend = GlBackend::Egl;
        o.debug = true;   // GL errors abort the test run
        return GlContext::create(o);
    }();
    context->make_current();
    return *context;
}

}  // namespace lc::test
