// Dual-paraboloid map: two images, front (z >= 0) and back (z < 0), each the orthographic
// picture of a reflecting paraboloid f(x, y) = 1/2 - (x^2 + y^2) / 2 (x^2 + y^2 <= 1).
//
// Source: W. Heidrich and H.-P. Seidel, "View-independent Environment Maps",
// Eurographics/SIGGRAPH Workshop on Graphics Hardware 1998, section 3.
//     front:  (X, Y) = (dx, dy) / (1 + dz)        back:  (X, Y) = (dx, dy) / (1 - dz)
//     u = (X + 1) / 2,  v = (1 - Y) / 2           (image top row is +Y)
// and the inverse, with rho^2 = X^2 + Y^2,
//     d = (2X, 2Y, +-(1 - rho^2)) / (1 + rho^2).
// The lecture's fragment shader (xy / (2 (1 +- z)) + 1/2) agrees. The map is conformal;
// texel solid angle varies 4:1 between the rim and the centre of each half.
//
// Both halves use the same X = +x, Y = +y, so the two rims are the same circle point for
// point: a direction on the equator z = 0 has the same (u, v) in both images. Seen from the
// centre, the back image reads the right way round and the front one is mirrored.
//
//         front (+Z)               back (-Z)        stored side by side: front left,
//        .-'''''-.                .-'''''-.         back right (2N x N), or as two files.
//      /    +Y    \             /    +Y    \   .
//     | -X  +Z  +X |           | -X  -Z  +X |
//      \    -Y    /             \    -Y    /
//        '-.....-'                '-.....-'
//
// Outside the unit disk the same formula continues smoothly into the other hemisphere:
// toDirection returns that direction there, so conversions fill those texels with real
// data ("guard" texels) and bilinear lookups near the rim stay continuous. Lookups pick the
// half by the sign of z (z = +-0 goes front); with the guard fill no blend is needed.
#pragma once

#include "envmap/mapping/common.h"

namespace envmap::paraboloid {

enum Half : int { Front = 0, Back = 1 };

template <class T> FaceUV<T> toFace(Vec3<T> d) {
    auto n = safeNormalize(d);
    if (!n) return {};
    const Vec3<T> r = *n;
    const int half = (r.z >= T(0)) ? Front : Back;
    const T den = T(1) + std::abs(r.z);  // in [1, 2]: never cancels
    return {half, (r.x / den + T(1)) * T(0.5), (T(1) - r.y / den) * T(0.5)};
}

template <class T> constexpr Vec2<T> toDisk(T u, T v) { return {T(2) * u - T(1), T(1) - T(2) * v}; }

template <class T> constexpr bool inDomain(T u, T v) {
    const Vec2<T> p = toDisk(u, v);
    return p.x * p.x + p.y * p.y <= T(1);
}

// (half, u, v) -> unit direction; outside the disk, the continuation into the other half.
template <class T> Vec3<T> toDirection(int half, T u, T v) {
    const Vec2<T> p = toDisk(u, v);
    const T rho2 = p.x * p.x + p.y * p.y;
    const T s = T(1) / (T(1) + rho2);
    const T z = (T(1) - rho2) * s;
    return {T(2) * p.x * s, T(2) * p.y * s, half == Front ? z : -z};
}

}  // namespace envmap::paraboloid
