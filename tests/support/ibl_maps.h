// Maps and measures shared by the prefiltered-lighting tests (test_ibl.cpp, test_ibl_gpu.cpp):
// a constant map, the small bright sun peers fail on, the largest deviation from a value, and
// the continuity of a cube across its face edges.
#pragma once

#include "synthetic.h"

#include <envmap/envmap.h>
#include <envmap/formats.h>
#include <envmap/mapping/cube.h>
#include <envmap/mapping/latlong.h>

#include <algorithm>
#include <cmath>

namespace envmap::test {

inline EnvMap constantMap(Format f, int size, float value) {
    EnvMap m(f, size, 3);
    std::fill(m.storage().pixels().begin(), m.storage().pixels().end(), value);
    return m;
}

// Largest |texel / value - 1| over every channel of a map.
inline double maxRelativeDeviation(const EnvMap& m, double value) {
    double worst = 0;
    for (float v : m.storage().pixels()) worst = std::max(worst, std::abs(v / value - 1.0));
    return worst;
}

// The small bright sun of bench/accuracy/synthetic.h (a 0.5-degree sun of radiance 1e5 over a
// sky of 1, its energy in one texel of a 1024-wide lat-long).
inline EnvMap smallBrightSun() { return makeSmallBrightSun(); }


// Seams: the RMS difference between each face's edge texels and the texel on the adjacent
// face beyond the edge, over the RMS difference between the edge texels and their inward
// neighbours (the same step inside the face). A face edge the reconstruction or the
// prefilter breaks makes the first much larger than the second.
inline double seamRatio(const EnvMap& cube) {
    const int n = cube.faceWidth();
    double across = 0, inside = 0;
    for (int f = 0; f < 6; ++f)
        for (int e = 0; e < 4; ++e)
            for (int i = 0; i < n; ++i) {
                const int x = e == 0 ? 0 : e == 1 ? n - 1 : i, y = e == 2 ? 0 : e == 3 ? n - 1 : i;
                const int ix = e == 0 ? 1 : e == 1 ? n - 2 : x, iy = e == 2 ? 1 : e == 3 ? n - 2 : y;
                // The texel centre one texel beyond the edge, on the face plane continued.
                const double u = (x + 0.5 + (e == 0 ? -1 : e == 1 ? 1 : 0)) / n;
                const double v = (y + 0.5 + (e == 2 ? -1 : e == 3 ? 1 : 0)) / n;
                const FaceUV<double> p = cube::toFace(cube::toCubePoint(f, u, v));
                const int gx = std::clamp(int(p.u * n), 0, n - 1), gy = std::clamp(int(p.v * n), 0, n - 1);
                const float* a = cube.face(f).at(x, y);
                const float* b = cube.face(p.face).at(gx, gy);
                const float* c = cube.face(f).at(ix, iy);
                for (int k = 0; k < 3; ++k) {
                    across += double(a[k] - b[k]) * double(a[k] - b[k]);
                    inside += double(a[k] - c[k]) * double(a[k] - c[k]);
                }
            }
    return std::sqrt(across / std::max(inside, 1e-300));
}

}  // namespace envmap::test
