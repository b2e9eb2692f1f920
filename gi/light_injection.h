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

// What cone tracing reads: level 0 per side of each voxel's surface (front,
// back, and the side axes that tell them apart) and, for levels 1.., one
// volume per travel direction (+x, -x, +y, -y, +z, -z).
struct RadianceVolume {
    GLuint base = 0;        // level 0, front sides (RGBA16F)
    GLuint base_back = 0;   // level 0, back sides
    GLuint side_axis = 0;   // the voxels' side axes (Voxelizer::normal())
    GLuint aniso[6] = {};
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
    Texture aniso_[6];
};

}  // namespace lc
