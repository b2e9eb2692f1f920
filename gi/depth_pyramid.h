// Farthest-depth pyramid of the VRLM depth maps: level k (k >= 1) of a map
// holds, per texel, the largest stored depth of the map pixels it covers, so
// a test of a whole tile of texels against a map reads a few texels of one level.
// A level is floor-halved as GL mips are; its last texel in x (y) also covers
// the odd pixel left over, so texel i of level k covers map pixels
// [i 2^k, (i+1) 2^k) and the last one every pixel to the map's edge. Level k
// is stored at level k - 1 of an R32F 2D array, one layer per depth map.
#pragma once

#include "engine/gl_objects.h"
#include "engine/shader.h"

namespace lc {

class DepthPyramid {
public:
    DepthPyramid();

    // (Re)allocates for `layers` maps of width x height (keeps what fits).
    void resize(int width, int height, int layers);
    // Rebuilds every level of `layer` from the depth map array `depth_maps`.
    void build(GLuint depth_maps, int layer);

    GLuint texture() const { return levels_.id(); }
    int levels() const { return level_count_; }   // levels 1..levels() are stored

private:
    Program program_;
    Texture levels_;
    int width_ = 0, height_ = 0, layers_ = 0, level_count_ = 0;
};

}  // namespace lc
