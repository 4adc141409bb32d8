// Dual-paraboloid map: two images, front (z >= 0) and back (z < 0), each the orthographic
// picture of a reflecting paraboloid f(x, y) = 1/2 - (x^2 + y^2) / 2 (x^2 + y^2 <= 1).
//
// Source: W. Heidrich and H.-P. Seidel, "View-independent Environment Maps",
// Eurographics/SIGGRAPH Workshop on Graphics Hardware 1998, section 3.
//     front:  (X, Y) = (dx, dy) / (1 + dz)        back:  (X, Y) = (dx, dy) / (1 - dz)
//     u = (X + 1) / 2,  v = (1 - Y) / 2           (image top row is +Y)
// and the inverse, with rho^2 = X^2 + Y^2,
//     d = (2X, 2Y, +-(1 - rho^2)) / (1 + rho^2).
// Equivalently (X, Y) = xy / (1 +- z) for a unit direction. The map is conformal;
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
// data ("guard" texels) and bilinear lookups near the rim stay continuous. toFace picks the
// half by the sign of z (z = +-0 goes front); within one texel of the rim the sampler also
// blends the two halves' values linearly in z (sampler.h), so a lookup is continuous across
// the seam whichever half it starts from.
#pragma once

#include "envmap/mapping/common.h"
#include "envmap/mapping/solid_angle.h"

#include <array>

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

// Every fact of the format in one place (envmap/formats.h lists the formats).
struct Mapping : SquareFaces {
    static constexpr Format format = Format::Paraboloid;
    static constexpr std::array<std::string_view, 2> names{"paraboloid", "dualparaboloid"};
    static constexpr const char* label = "paraboloid";  // for plots and tables
    static constexpr int faces = 2;
    static constexpr bool disk = true;
    static constexpr Seams seams = Seams::DiskHalves;
    // The value of OpenEXR's `envmap` attribute for this format ("" where ImfEnvmap has none).
    static constexpr const char* exrEnvmap = "";
    static constexpr bool rowsAlike = false;


    // The smallest level of a mip chain (4 texels across).
    static constexpr int smallestLevel = 4;

    template <class T> static FaceUV<T> toFace(Vec3<T> d) { return paraboloid::toFace(d); }
    template <class T> static Vec3<T> toDirection(int half, T u, T v) { return paraboloid::toDirection(half, u, v); }
    template <class T> static bool inDomain(T u, T v) { return paraboloid::inDomain(u, v); }

    // Stereographic: dOmega = 4 dX dY / (1 + rho^2)^2 = 16 du dv / (1 + rho^2)^2 in the disk.
    static double solidAngleDensity(double u, double v) {
        const Vec2d p = toDisk(u, v);
        const double r2 = p.x * p.x + p.y * p.y;
        return r2 <= 1.0 ? 16.0 / ((1 + r2) * (1 + r2)) : 0.0;
    }
    // Conformal: dX / dtheta = (1 + rho^2) / 2 in every direction.
    static TexelDensity texelDensity(int w, int, double u, double v) {
        const Vec2d p = toDisk(u, v);
        const double d = 0.25 * w * (1 + p.x * p.x + p.y * p.y);
        return {d, d};
    }
    static double texelSolidAngle(Grid g, int size, int x, int y) { return paraboloid::texelSolidAngle(g, size, x, y); }
    // At the centre X = tan(theta/2) moves 2/N per texel, so theta moves 4/N.
    static double centreTexelAngle(int size) { return 4.0 / size; }
    static double anisotropyFromOneMinusRho2(double) { return paraboloid::anisotropy(); }

    static double cubeEquivalent(int size) { return size / 2.0; }
    static int sizeForCubeEquivalent(double e) { return std::max(1, int(std::lround(2 * e))); }

    static constexpr std::array<Layout, 1> shapeLayouts{Layout::SideBySide};
    static constexpr std::array<Layout, 1> otherLayouts{Layout::Separate};
    // 2:1 is also a lat-long: a paraboloid is only read as one when --from says so.
    static constexpr bool detectedByShape = false;
    static Layout defaultLayout(bool) { return Layout::SideBySide; }
    static constexpr std::array<std::string_view, 2> faceNames{"front", "back"};
    static constexpr const char* shapes = "a dual-paraboloid map is 2N x N (front | back) or two N x N files named with '%'";
};

}  // namespace envmap::paraboloid
