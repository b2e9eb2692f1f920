// Light injection: fills the radiance volume (RGBA16F, premultiplied
// radiance + opacity) from the voxels, the lights' shadow maps, the area
// lights (emissive surfaces), emission and bounced light, then builds its
// anisotropic mips (VoxelGrid::levels() levels in all). Redone only when
// lights or geometry change (or after a bounce).
#pragma once

#include "engine/light_set.h"
#include "engine/stage_timer.h"
#include "gi/area_light_set.h"
#include "gi/voxelizer.h"

namespace lc {

// The anisotropic mips (levels 1.. of the volume) keep one volume per travel
// direction, the two of an axis side by side along that axis in one texture:
// +axis at texels [0, half), an empty gap, -axis at [half + gap, 2 half + gap)
// (level 0 of the mips; every level halves all three). A cone picks its side
// by an offset in the coordinate instead of by sampler, so each of its three
// fetches per step reads one texture (selecting between two samplers cost
// both fetches on llvmpipe). The gap is one texel wide at the coarsest level,
// so filtering across it reads zeros, as it reads the empty border at the
// volume's edges.
struct AnisoLayout {
    int half = 1;     // texels per edge of one direction's volume at mip level 0 (resolution / 2)
    int gap = 1;      // empty texels between the two directions at mip level 0
    int levels = 1;   // mip levels (the volume's levels 1..)

    static AnisoLayout for_grid(const VoxelGrid& grid);
    int width() const { return 2 * half + gap; }       // the packed axis's extent at level 0
    int negative_offset() const { return half + gap; }  // where -axis starts at level 0
};

// What cone tracing reads: level 0 per side of each voxel's surface (front,
// back, and the side axes that tell them apart) and, for levels 1.., one
// texture per axis holding both travel directions (+x/-x, +y/-y, +z/-z; see
// AnisoLayout).
struct RadianceVolume {
    GLuint base = 0;        // level 0, front sides (RGBA16F)
    GLuint base_back = 0;   // level 0, back sides
    GLuint side_axis = 0;   // the voxels' side axes (Voxelizer::normal())
    GLuint occupancy = 0;   // where cells of levels 1.. hold matter (Voxelizer::occupancy())
    GLuint aniso_pairs[3] = {};
    AnisoLayout layout;
};

class LightInjection {
public:
    explicit LightInjection(const VoxelGrid& grid);

    // `bounce`: an RGBA16F volume of bounced radiance per voxel, or 0 for none.
    // `area_lights`: the emitters whose direct light the voxels get
    // analytically, or null for none (a later bounce: the bounce volume
    // already carries their reflected light).
    void run(const Voxelizer& voxels, const LightSet& lights, const AreaLightSet* area_lights, GLuint bounce,
             StageTimer* timer = nullptr, bool direct = true);

    RadianceVolume radiance() const;

private:
    void build_mips();

    VoxelGrid grid_;
    Program program_, mip_program_;
    AreaLightSet empty_area_lights_;
    Texture radiance_, radiance_back_, empty_bounce_;
    GLuint side_axis_ = 0;   // the voxel normal volume of the last run()
    GLuint occupancy_ = 0;   // and its occupancy volume
    AnisoLayout layout_;
    Texture aniso_pairs_[3];
};

}  // namespace lc
