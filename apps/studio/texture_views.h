// GPU conversions of the engine's textures into RGBA8 images the studio's
// panels can show with ImGui::Image (ImGui samples as float: an R8UI or 3D
// texture cannot be shown directly). One compute pass per view, each in its
// own shaders/studio_*.comp; every pass restores the GL state it changes.
#pragma once

#include "engine/gl_objects.h"
#include "engine/scene.h"
#include "engine/shader.h"
#include "gi/light_injection.h"

#include <cstddef>

namespace lc {

class TexelGBuffer;

// An RGBA8 2D texture that is reallocated when its size changes.
class ViewTexture {
public:
    // Returns true when it was (re)allocated.
    bool ensure(int width, int height);
    GLuint id() const { return texture_.id(); }
    int width() const { return width_; }
    int height() const { return height_; }

private:
    Texture texture_;
    int width_ = 0, height_ = 0;
};

struct MarkCounts {
    std::size_t specular_only = 0, diffuse_only = 0, both = 0, valid = 0;
};

// Markmap (R8UI) -> colours per bit, plus counts per bit pattern.
class MarkmapView {
public:
    MarkmapView();
    MarkCounts run(GLuint markmap, GLuint tsg_position, int resolution);
    GLuint texture() const { return out_.id(); }

private:
    Program program_;
    Buffer counts_;
    ViewTexture out_;
};

enum class TsgChannel : int { Position = 0, Normal = 1, Albedo = 2, Material = 3, Validity = 4 };

// One TSG channel -> display colours.
class TsgView {
public:
    TsgView();
    void run(const TexelGBuffer& tsg, TsgChannel channel, const Bounds& bounds);
    GLuint texture() const { return out_.id(); }

private:
    Program program_;
    ViewTexture out_;
};

// Lightmap RGB or A with exposure, optional chart outlines.
class LightmapView {
public:
    LightmapView();
    void run(GLuint lightmap, GLuint tsg_position, int resolution, bool alpha, float exposure_ev, bool outline);
    GLuint texture() const { return out_.id(); }

private:
    Program program_;
    ViewTexture out_;
};

class LightmapRefiner;

// The refinement's per-texel paths (mode 0) or relative SE (mode 1) as a heat map.
class RefineView {
public:
    RefineView();
    void run(const LightmapRefiner& refiner, int resolution, int mode);
    GLuint texture() const { return out_.id(); }

private:
    Program program_;
    ViewTexture out_;
};

enum class VoxelChannel : int { Albedo = 0, Radiance = 1, Opacity = 2 };

struct VoxelSlice {
    VoxelChannel channel = VoxelChannel::Radiance;
    int axis = 2;        // slice normal: 0 x, 1 y, 2 z
    int slice = 0;       // at the chosen level
    int level = 0;       // 0 .. levels - 1 (albedo: 0 only)
    float exposure_ev = 0.0f;
};

// One slice of the voxel albedo or radiance volume.
class VoxelSliceView {
public:
    VoxelSliceView();
    // `albedo`: the voxelizer's RGBA8 volume; `radiance`: the injected one
    // with its anisotropic mips; `resolution`: level-0 voxels per edge.
    void run(GLuint albedo, const RadianceVolume& radiance, int resolution, const VoxelSlice& slice);
    GLuint texture() const { return out_.id(); }
    int size() const { return out_.width(); }

private:
    Program program_;
    ViewTexture out_;
};

// Linear HDR frame -> display RGBA8 (exposure + sRGB).
class DisplayPass {
public:
    DisplayPass();
    void run(GLuint hdr, int width, int height, float exposure_ev);
    GLuint texture() const { return out_.id(); }

private:
    Program program_;
    ViewTexture out_;
};

}  // namespace lc
