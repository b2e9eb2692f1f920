// Light injection: fills the radiance volume (RGBA16F, premultiplied
// radiance + opacity, with a mip chain of VoxelGrid::levels() levels) from
// the voxels, the lights' shadow maps, emission and bounced light.
// Redone only when lights or geometry change (or after a bounce).
#pragma once

#include "engine/light_set.h"
#include "engine/stage_timer.h"
#include "gi/voxelizer.h"

namespace lc {

class LightInjection {
public:
    explicit LightInjection(const VoxelGrid& grid);

    // `bounce`: an RGBA16F volume of bounced radiance per voxel, or 0 for none.
    void run(const Voxelizer& voxels, const LightSet& lights, GLuint bounce, StageTimer* timer = nullptr,
             bool direct = true);

    GLuint radiance() const { return radiance_.id(); }
    GLuint empty_bounce() const { return empty_bounce_.id(); }

private:
    VoxelGrid grid_;
    Program program_;
    Texture radiance_, empty_bounce_;
};

}  // namespace lc
