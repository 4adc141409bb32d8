// Numerical integration of a mapping over one texel, independent of the library's exact
// texel solid angles: the texel split into k x k sub-cells, each sub-cell the geodesic
// quadrilateral between its mapped corners (two van Oosterom-Strackee triangles between unit
// vectors). The sum converges as O(1/k^2) to the texel's solid angle and uses nothing but
// faceToDirection.
#pragma once

#include <envmap/envmap.h>

#include <cmath>

namespace envmap::test {

inline double integrateTexel(Format f, Grid g, int n, int x, int y, int k, int face = 0) {
    const Vec2d bu = gridTexelBounds<double>(g, x, n), bv = gridTexelBounds<double>(g, y, n);
    auto tri = [](const Vec3d& a, const Vec3d& b, const Vec3d& c) {
        const double det = std::abs(glm::dot(a, glm::cross(b, c)));
        return 2 * std::atan2(det, 1 + glm::dot(a, b) + glm::dot(a, c) + glm::dot(b, c));
    };
    double sum = 0;
    for (int j = 0; j < k; ++j)
        for (int i = 0; i < k; ++i) {
            const double u0 = bu.x + (bu.y - bu.x) * i / k, u1 = bu.x + (bu.y - bu.x) * (i + 1) / k;
            const double v0 = bv.x + (bv.y - bv.x) * j / k, v1 = bv.x + (bv.y - bv.x) * (j + 1) / k;
            const Vec3d a = faceToDirection(f, face, u0, v0), b = faceToDirection(f, face, u1, v0),
                        c = faceToDirection(f, face, u1, v1), d = faceToDirection(f, face, u0, v1);
            sum += tri(a, b, c) + tri(a, c, d);
        }
    return sum;
}

}  // namespace envmap::test
