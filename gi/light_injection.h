// Light injection: fills the radiance volume (RGBA16F, premultiplied
// radiance + opacity) from the voxels, the lights' shadow maps, emission and
// bounced light, then builds its anisotropic mips (VoxelGrid::levels() levels
// in all). Redone only when lights or geometry change (or after a bounce).
#pragma once

#include "engine/light_set.h"
#include "engine/stage_timer.h"
#include "gi/voxelizer.h"

namespace lc {

// What cone tracing reads: the isotropic level 0 and, for levels 1.., one
// volume per travel direction (+x, -x, +y, -y, +z, -z).
struct RadianceVolume {
    GLuint base = 0;
    GLuint aniso[6] = {};
};

class LightInjection {
public:
    explicit LightInjection(const VoxelGrid& grid);

    // `bounce`: an RGBA16F volume of bounced radiance per voxel, or 0 for none.
    void run(const Voxelizer& voxels, const LightSet& lights, GLuint bounce, StageTimer* timer = nullptr,
             bool direct = true);

    RadianceVolume radiance() const;

private:
    void build_mips();

    VoxelGrid grid_;
    Program program_, mip_program_;
    Texture radiance_, empty_bounce_;
    Texture aniso_[6];
};

}  // namespace lc
