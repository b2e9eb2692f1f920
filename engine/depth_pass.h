// The scene's depth alone, as viewers see it (the VRLM depth maps, the
// per-pixel renderer's pre-pass): single-sided back faces culled, alpha-masked
// cut-outs are holes. Opaque materials get a fragment stage with no work, so
// the rasterizer never runs a shader with `discard` for them (on llvmpipe
// about a sixth of Sponza's three depth maps, docs/rendering.md).
#pragma once

#include "engine/gpu_scene.h"
#include "engine/shader.h"

#include <glm/glm.hpp>

namespace lc {

class DepthPass {
public:
    DepthPass();

    // Draws every draw of `scene` into the bound framebuffer's depth (depth
    // test and writes as the caller set them; culling is set per material).
    void draw(const GpuScene& scene, const glm::mat4& view_proj) const;

private:
    Program opaque_, masked_;   // depth_only.frag without / with LC_ALPHA_MASK
};

}  // namespace lc
