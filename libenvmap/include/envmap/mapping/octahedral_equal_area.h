// Equal-area octahedral map: one N x N square whose every texel covers exactly 4 pi / N^2.
//
// Source: P. Clarberg, "Fast Equal-Area Mapping of the (Hemi)Sphere using SIMD", Journal of
// Graphics Tools 13(3), 2008; the orientation and the square's coordinates are pbrt-v4's
// (EqualAreaSquareToSphere / EqualAreaSphereToSquare / WrapEqualAreaSquare in
// src/pbrt/util/math.h), so that pbrt's `imagemap` infinite light reads our output.
//
// In the map's frame (X, Y, Z) (common.h: toOctahedralFrame, our +Y is Z) with s = 2u - 1,
// t = 2v - 1 and, in the upper half |s| + |t| <= 1,
//     r = |s| + |t|,   phi = (pi / 2) |t| / r,   Z = 1 - r^2,
//     (X, Y) = r sqrt(2 - r^2) (cos phi sgn s, sin phi sgn t),
// and the lower half folded onto it across the diamond |s| + |t| = 1 ((|s|, |t|) ->
// (1 - |t|, 1 - |s|), Z < 0). With dZ = -2 r dr and dphi / (dr, d|t|) of determinant
// (pi / 2) / r, dOmega = dZ dphi = 2 r dr dphi = pi ds dt = 4 pi du dv: the Jacobian is the
// constant 4 pi, so a texel's solid angle is 4 pi times its area in (u, v), which for the
// cell grid is 4 pi / N^2 for every texel. (The map is Lambert's azimuthal equal-area
// projection composed with Shirley and Chiu's concentric square-to-disk map, whose radius
// is the L1 norm here: both preserve area.)
//
//          v = 0
//     +-------------+       centre (u, v) = (1/2, 1/2): Z = our +Y (up)
//     | \    -X   / |       the diamond |s| + |t| = 1: the horizon Y = 0
//     |   \     /   |       the four corners: our -Y (down)
//     | +Z  +Y   -Z |       u -> +X of the map = our -Z; v (down the image) -> the map's
//     |   /     \   |       +Y = our +X. Across an edge the square continues on the same
//     | /    +X   \ |       edge mirrored about its middle (foldOctahedralSquare).
//     +-------------+
//          v = 1
//
// The inverse takes r^2 = 1 - |Z| as (X^2 + Y^2) / (1 + |Z|) (no cancellation at the poles)
// and the angle as atan2 of the absolute components (pbrt uses a polynomial for atan; this
// is the exact function), so direction -> square -> direction holds to ~1e-15 in double.
#pragma once

#include "envmap/mapping/common.h"
#include "envmap/mapping/solid_angle.h"

#include <array>

namespace envmap::octahedral_equal_area {

// direction -> (u, v). d need not be normalised; zero and non-finite vectors give the centre.
template <class T> FaceUV<T> toFace(Vec3<T> d) {
    auto n = safeNormalize(d);
    if (!n) return {};
    const Vec3<T> p = toOctahedralFrame(*n);
    const T ax = std::abs(p.x), ay = std::abs(p.y), az = std::abs(p.z);
    const T r = std::sqrt((ax * ax + ay * ay) / (T(1) + az));
    T a = T(0), b = T(0);  // |s|, |t| in the upper half
    if (r > T(0)) {
        const T k = r * (T(2) / kPi<T>);
        a = k * std::atan2(ax, ay);
        b = k * std::atan2(ay, ax);
    }
    if (p.z < T(0)) {
        const T a0 = a;
        a = T(1) - b;
        b = T(1) - a0;
    }
    const T s = std::copysign(a, p.x), t = std::copysign(b, p.y);
    return {0, (s + T(1)) * T(0.5), (t + T(1)) * T(0.5)};
}

// Every (u, v) of the square is in the domain.
template <class T> constexpr bool inDomain(T u, T v) {
    return u >= T(0) && u <= T(1) && v >= T(0) && v <= T(1);
}

// (u, v) -> unit direction; (u, v) outside the square are folded back into it first.
template <class T> Vec3<T> toDirection(T u, T v) {
    const Vec2<T> f = foldOctahedralSquare(u, v);
    const T s = T(2) * f.x - T(1), t = T(2) * f.y - T(1);
    const T as = std::min(T(1), std::abs(s)), at = std::min(T(1), std::abs(t));
    const bool upper = as + at <= T(1);
    // (a, b): the point folded into the upper half; q = 1 - r, the distance to the horizon.
    const T a = upper ? as : T(1) - at, b = upper ? at : T(1) - as;
    const T r = a + b;
    const T q = upper ? (T(1) - as) - at : (as - T(1)) + at;
    const T z = q * (T(1) + r);  // 1 - r^2
    const T phi = r > T(0) ? (kPi<T> / T(2)) * (b / r) : T(0);
    const T sinTheta = r * std::sqrt(T(1) + z);  // r sqrt(2 - r^2)
    const Vec3<T> p{std::copysign(sinTheta * std::cos(phi), s), std::copysign(sinTheta * std::sin(phi), t),
                    upper ? z : -z};
    return fromOctahedralFrame(p);
}

// Every fact of the format in one place (envmap/formats.h lists the formats).
struct Mapping : SquareFaces {
    static constexpr Format format = Format::OctahedralEqualArea;
    static constexpr std::array<std::string_view, 3> names{"octahedral-equal-area", "equal-area-octahedral", "equiarea"};
    static constexpr const char* label = "octahedral equal-area";  // for plots and tables
    static constexpr int faces = 1;
    static constexpr bool disk = false;  // the whole square is the domain
    static constexpr Seams seams = Seams::OctahedralFold;
    // The value of OpenEXR's `envmap` attribute for this format ("" where ImfEnvmap has none).
    static constexpr const char* exrEnvmap = "";
    // Texel statistics are the same under the 8 symmetries of the square.
    static constexpr bool rowsAlike = false;

    // The smallest level of a mip chain (4 texels across).
    static constexpr int smallestLevel = 4;

    template <class T> static FaceUV<T> toFace(Vec3<T> d) { return octahedral_equal_area::toFace(d); }
    template <class T> static Vec3<T> toDirection(int, T u, T v) { return octahedral_equal_area::toDirection(u, v); }
    template <class T> static bool inDomain(T u, T v) { return octahedral_equal_area::inDomain(u, v); }
    // Pieces of the square on which the mapping is smooth: the area filter's remapping does
    // not straighten a footprint across their borders (the axes and the diamond).
    static int smoothPiece(double u, double v) { return octahedralPiece(u, v); }

    // Equal-area: dOmega = 4 pi du dv everywhere (header comment).
    static double solidAngleDensity(double, double) { return 4.0 * kPi<double>; }
    // The Jacobian of (a, b) = (|s|, |t|) folded into the upper half, in the frame
    // (e_theta, e_phi): rows dtheta = (2 / sqrt(2 - r^2)) (1, 1) and
    // sin(theta) dphi = (pi / 2) (sqrt(2 - r^2) / r) (-b, a) / r, determinant pi.
    static TexelDensity texelDensity(int w, int, double u, double v) {
        double a = std::min(1.0, std::abs(2 * u - 1)), b = std::min(1.0, std::abs(2 * v - 1));
        if (a + b > 1) {
            const double a0 = a;
            a = 1 - b;
            b = 1 - a0;
        }
        const double r = a + b, r2 = r * r;
        const double q = r > 0 ? (a * a + b * b) / r2 : 0.5;
        const double f = 8.0 / (2.0 - r2) + (2.0 - r2) * (kPi<double> * kPi<double> / 4.0) * q;
        return densityFromJacobian(f, kPi<double>, w);
    }
    static double texelSolidAngle(Grid g, int size, int x, int y) {
        return octahedral_equal_area::texelSolidAngle(g, size, x, y);
    }
    // At the centre theta = sqrt(2) r to first order, and r moves 2/N per texel along an axis.
    static double centreTexelAngle(int size) { return 2.0 * std::sqrt(2.0) / size; }

    // N/2 texels span 90 degrees along the horizon and from the pole to it, as a cube face.
    static double cubeEquivalent(int size) { return size / 2.0; }
    static int sizeForCubeEquivalent(double e) { return std::max(1, int(std::lround(2 * e))); }

    static constexpr std::array<Layout, 1> shapeLayouts{Layout::Single};
    static constexpr std::array<Layout, 0> otherLayouts{};
    // N x N is also a sphere map: an octahedral map is only read as one when --from says so.
    static constexpr bool detectedByShape = false;
    static Layout defaultLayout(bool) { return Layout::Single; }
    static constexpr std::array<std::string_view, 0> faceNames{};
    static constexpr const char* shapes = "an equal-area octahedral map is N x N";
    static constexpr const char* singleShape = "N x N (square)";
};

}  // namespace envmap::octahedral_equal_area
