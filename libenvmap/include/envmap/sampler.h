// Point lookups of an environment map by direction: the reconstruction used by the CPU
// conversion, the bakers' background and the CPU preview.
//
// Bilinear reconstruction is continuous over the whole sphere. Texels a bilinear footprint
// needs beyond a face's edge come from a border table built once (O(perimeter), not
// O(texels)): for cube faces the adjacent face's edge texel (as OpenGL's seamless cube
// filtering reads it) with each corner the mean of the three texels meeting there; for
// lat-long maps the wrapped column or, over a pole, the row turned by 180 degrees; for disk
// formats the guard value — the paraboloid's continuation into the other half, or the
// sphere map's nearest texel inside the disk along the same radius.
#pragma once

#include "envmap/convert.h"
#include "envmap/envmap.h"

#include <vector>

namespace envmap {

class EnvSampler {
public:
    // `map` must outlive the sampler. Filter::Area and Bicubic are not point filters:
    // they are rejected here (Error(Usage)).
    EnvSampler(const EnvMap& map, Filter filter);

    // Writes map.channels() floats for direction d (need not be normalised).
    void sample(const Vec3d& d, float* out) const;
    // Same, at a known (face, u, v) of the map.
    void sampleFace(int face, double u, double v, float* out) const;

    // The texel value at integer texel coordinates, x in [-1, w], y in [-1, h].
    const float* fetch(int face, int x, int y) const;

    const EnvMap& map() const { return map_; }
    Filter filter() const { return filter_; }

private:
    void buildBorders();
    const float* border(int face, int x, int y) const;
    const float* guardTexel(int face, int x, int y) const;

    const EnvMap& map_;
    Filter filter_;
    int w_ = 0, h_ = 0, c_ = 0;
    // Border texels of each face: index (face, slot) with slots 0..w+1 for the row above,
    // w+2..2w+3 below, then the columns left and right (h each).
    std::vector<float> borders_;
    int borderStride_ = 0;
    // Disk formats: [first, last] texel column inside the disk for each row (last < first if none).
    std::vector<int> spanFirst_, spanLast_;
};

}  // namespace envmap
