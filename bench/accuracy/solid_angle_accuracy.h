// Accuracy of the library's texelSolidAngle (envmap/analyze.h) against the 113-bit reference
// of solid_angle_reference.h. Verification code for the tests and `envmap-bench solid-angle`,
// not part of the library.
#pragma once

#include <envmap/envmap.h>

#include <cstdint>

namespace envmap {

// Accuracy of texelSolidAngle against a 113-bit reference (binary128: four-corner antiderivative
// for the cube, sine difference for the lat-long, Green's theorem on the clipped texel for the
// disk formats), and of the textbook formulas evaluated in double and in float. One face is
// checked (all faces have the same values); all of its texels when there are at most maxTexels,
// otherwise an even grid of about maxTexels texels plus every texel the rim cuts in the
// sampled rows.
struct SolidAngleAccuracy {
    Format format = Format::Cube;
    Grid grid = Grid::Cell;
    int size = 0;
    std::int64_t texelsChecked = 0, partialChecked = 0;
    bool allTexels = false;
    double maxRelError = 0;             // library
    double maxRelErrorPartial = 0;      // library, texels the rim cuts
    double maxRelErrorNaiveDouble = 0;  // textbook formula in double
    double maxRelErrorNaiveFloat = 0;   // textbook formula in float
    double faceTotalRelError = 0;       // |sum - exact| / exact over the face when allTexels, else 0
    int worstX = 0, worstY = 0;         // texel with the library's largest error
};
// Throws Error(Usage) for a size faceDims refuses.
SolidAngleAccuracy measureSolidAngleAccuracy(Format f, Grid g, int size, std::int64_t maxTexels = 4096,
                                             int threads = 0);

}  // namespace envmap
