// Direction helpers shared by the tests: the angle between two directions, and OpenEXR's
// ImfEnvmap CubeMap layout restated from its source as a test reference.
#pragma once

#include <envmap/envmap.h>
#include <envmap/formats.h>
#include <envmap/image.h>
#include <envmap/mapping/common.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace envmap::test {

// The direction map of a format: every texel holds its own centre direction (mapping/<format>.h
// on grid g), as a float RGB map.
inline EnvMap directionMap(Format f, int size, Grid g = Grid::Cell) {
    EnvMap m(f, size, 3, g);
    for (int face = 0; face < m.faceCount(); ++face)
        for (int y = 0; y < m.faceHeight(); ++y)
            for (int x = 0; x < m.faceWidth(); ++x) {
                const Vec3d d = faceToDirection(f, face, gridCentre<double>(g, x, m.faceWidth()),
                                                gridCentre<double>(g, y, m.faceHeight()));
                for (int c = 0; c < 3; ++c) m.face(face).at(x, y)[c] = float(d[c]);
            }
    return m;
}

// Whether two maps of the same format and size hold the same bits in their first three channels
// at every texel inside the domain (a disk's outside may differ).
inline bool sameTexelsInDomain(const EnvMap& a, const EnvMap& b) {
    if (a.format() != b.format() || a.size() != b.size() || a.storage().pixels().size() != b.storage().pixels().size())
        return false;
    for (int f = 0; f < a.faceCount(); ++f)
        for (int y = 0; y < a.faceHeight(); ++y)
            for (int x = 0; x < a.faceWidth(); ++x)
                if (a.texelInDomain(f, x, y) && std::memcmp(a.face(f).at(x, y), b.face(f).at(x, y), 3 * sizeof(float)) != 0)
                    return false;
    return true;
}

// atan2(|a x b|, a . b): accurate for tiny and near-pi angles alike; a, b need not be unit.
inline double angleBetween(const Vec3d& a, const Vec3d& b) {
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

// ImfEnvmap.cpp (OpenEXR), namespace CubeMap: face f occupies rows f*N..f*N+N-1 of the
// N x 6N strip; a position (px, py) in the face is the direction
//   +X (1, a, b)  -X (-1, a, b)  +Y (a, 1, b)  -Y (a, -1, b)  +Z (a, b, 1)  -Z (a, b, -1),
//   a = 2 px / (N-1) - 1, b = 2 py / (N-1) - 1,
// and is stored at face column / row (pixelPosition):
//   +X (py, N-1-px)  -X (N-1-py, N-1-px)  +Y (px, N-1-py)  -Y (px, py)  +Z (N-1-px, N-1-py)  -Z (px, N-1-py).
struct ImfCubeTexel {
    Vec3d direction;  // not normalised
    int col = 0, row = 0;
};
inline ImfCubeTexel imfCubeTexel(int f, int px, int py, int n) {
    const double a = 2.0 * px / (n - 1) - 1.0, b = 2.0 * py / (n - 1) - 1.0;
    switch (f) {
        case 0: return {{1, a, b}, py, n - 1 - px};
        case 1: return {{-1, a, b}, n - 1 - py, n - 1 - px};
        case 2: return {{a, 1, b}, px, n - 1 - py};
        case 3: return {{a, -1, b}, px, py};
        case 4: return {{a, b, 1}, n - 1 - px, n - 1 - py};
        default: return {{a, b, -1}, px, n - 1 - py};
    }
}

// The largest angle between the direction stored in an N x 6N strip of direction vectors and
// the direction ImfEnvmap assigns to that texel.
inline double worstImfCubeAngle(const Image& strip, int n) {
    double worst = 0;
    for (int f = 0; f < 6; ++f)
        for (int py = 0; py < n; ++py)
            for (int px = 0; px < n; ++px) {
                const ImfCubeTexel t = imfCubeTexel(f, px, py, n);
                const float* v = strip.at(t.col, f * n + t.row);
                worst = std::max(worst, angleBetween(Vec3d(v[0], v[1], v[2]), t.direction));
            }
    return worst;
}

}  // namespace envmap::test
