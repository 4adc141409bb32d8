// Octahedral map: one N x N square, the octahedron |X| + |Y| + |Z| = 1 unfolded onto it.
//
// Sources: T. Engelhardt and C. Dachsbacher, "Octahedron Environment Maps", Vision, Modeling
// and Visualization 2008; Z. H. Cigolle, S. Donow, D. Evangelakos, M. Mara, M. McGuire and
// Q. Meyer, "A Survey of Efficient Representations for Independent Unit Vectors", JCGT 3(2),
// 2014, section 3.6 (float32x3_to_oct / oct_to_float32x3). In the map's frame (X, Y, Z)
// (common.h: toOctahedralFrame, our +Y is Z, as for the equal-area map) with s = 2u - 1,
// t = 2v - 1:
//     direction -> (s, t) = (X, Y) / (|X| + |Y| + |Z|) where Z >= 0; where Z < 0 the same
//                  point folded across the diamond: (|s|, |t|) -> (1 - |t|, 1 - |s|)
//     (s, t)    -> the octahedron point (s, t, 1 - |s| - |t|) (folded back where
//                  |s| + |t| > 1), normalised.
// The layout is the equal-area map's (mapping/octahedral_equal_area.h draws it): centre +Y,
// diamond the horizon, corners -Y, and the same folds across the edges.
//
// Solid angle: within each of the eight triangles of the square the map to the octahedron
// is affine and the octahedron face is a plane at distance 1/sqrt(3), so dOmega = ds dt /
// |P|^3 (P the octahedron point, P . (1, 1, +-1) = 1) and a texel is the solid angle of a
// planar polygon, summed from spherical triangles (solid_angle.h). Texels are largest at
// the centre of each face and smallest at the octahedron's vertices; their ratio tends to
// 3 sqrt(3) (about 5.2) as N grows (the same as the cube's face centre to corner).
#pragma once

#include "envmap/mapping/common.h"
#include "envmap/mapping/solid_angle.h"

#include <array>

namespace envmap::octahedral {

// direction -> (u, v). d need not be normalised; zero and non-finite vectors give the centre.
template <class T> FaceUV<T> toFace(Vec3<T> d) {
    auto n = safeNormalize(d);
    if (!n) return {};
    const Vec3<T> p = toOctahedralFrame(*n);
    const T ax = std::abs(p.x), ay = std::abs(p.y), az = std::abs(p.z);
    const T l1 = ax + ay + az;
    T a = ax / l1, b = ay / l1;
    if (p.z < T(0)) {  // 1 - b and 1 - a, without their cancellation
        a = (ax + az) / l1;
        b = (ay + az) / l1;
    }
    const T s = std::copysign(a, p.x), t = std::copysign(b, p.y);
    return {0, (s + T(1)) * T(0.5), (t + T(1)) * T(0.5)};
}

template <class T> constexpr bool inDomain(T u, T v) {
    return u >= T(0) && u <= T(1) && v >= T(0) && v <= T(1);
}

// The octahedron point of face coordinates (|s|, |t|) (Z < 0 beyond the diamond).
template <class T> constexpr Vec3<T> octahedronPoint(T as, T at) {
    if (as + at <= T(1)) return {as, at, (T(1) - as) - at};
    return {T(1) - at, T(1) - as, (T(1) - as) - at};
}

// (u, v) -> unit direction; (u, v) outside the square are folded back into it first.
template <class T> Vec3<T> toDirection(T u, T v) {
    const Vec2<T> f = foldOctahedralSquare(u, v);
    const T s = T(2) * f.x - T(1), t = T(2) * f.y - T(1);
    const Vec3<T> q = octahedronPoint(std::min(T(1), std::abs(s)), std::min(T(1), std::abs(t)));
    const Vec3<T> p{std::copysign(q.x, s), std::copysign(q.y, t), q.z};
    return fromOctahedralFrame(glm::normalize(p));
}

// Every fact of the format in one place (envmap/formats.h lists the formats).
struct Mapping : SquareFaces {
    static constexpr Format format = Format::Octahedral;
    static constexpr std::array<std::string_view, 2> names{"octahedral", "octahedron"};
    static constexpr const char* label = "octahedral";  // for plots and tables
    static constexpr int faces = 1;
    static constexpr bool disk = false;  // the whole square is the domain
    static constexpr Seams seams = Seams::OctahedralFold;
    // The value of OpenEXR's `envmap` attribute for this format ("" where ImfEnvmap has none).
    static constexpr const char* exrEnvmap = "";
    // Texel statistics are the same under the 8 symmetries of the square.
    static constexpr bool rowsAlike = false;

    // The smallest level of a mip chain (4 texels across).
    static constexpr int smallestLevel = 4;

    template <class T> static FaceUV<T> toFace(Vec3<T> d) { return octahedral::toFace(d); }
    template <class T> static Vec3<T> toDirection(int, T u, T v) { return octahedral::toDirection(u, v); }
    template <class T> static bool inDomain(T u, T v) { return octahedral::inDomain(u, v); }
    // Pieces of the square on which the mapping is smooth: the area filter's remapping does
    // not straighten a footprint across their borders (the axes and the diamond).
    static int smoothPiece(double u, double v) { return octahedralPiece(u, v); }

    // dOmega = ds dt / |P|^3 = 4 du dv / |P|^3 (header comment).
    static double solidAngleDensity(double u, double v) {
        const Vec3d p = octahedronPoint(std::min(1.0, std::abs(2 * u - 1)), std::min(1.0, std::abs(2 * v - 1)));
        const double l = glm::length(p);
        return 4.0 / (l * l * l);
    }
    // The Jacobian of P / |P| for the upper-half point (the lower half is its mirror image
    // across the diamond): columns (P_s - n (n . P_s)) / |P| with P_s = (1, 0, -1),
    // P_t = (0, 1, -1); its determinant is 1 / |P|^3.
    static TexelDensity texelDensity(int w, int, double u, double v) {
        double a = std::min(1.0, std::abs(2 * u - 1)), b = std::min(1.0, std::abs(2 * v - 1));
        if (a + b > 1) {
            const double a0 = a;
            a = 1 - b;
            b = 1 - a0;
        }
        const Vec3d p{a, b, (1 - a) - b};
        const double l2 = glm::dot(p, p), l = std::sqrt(l2);
        const double ns = (a - p.z) / l, nt = (b - p.z) / l;  // n . P_s, n . P_t
        const double f = ((2 - ns * ns) + (2 - nt * nt)) / l2;
        return densityFromJacobian(f, 1.0 / (l2 * l), w);
    }
    static double texelSolidAngle(Grid g, int size, int x, int y) { return octahedral::texelSolidAngle(g, size, x, y); }
    // At the centre the octahedron face is tangent to the sphere: 2/N of s per texel.
    static double centreTexelAngle(int size) { return 2.0 / size; }

    // N/2 texels span 90 degrees along the horizon and from the pole to it, as a cube face.
    static double cubeEquivalent(int size) { return size / 2.0; }
    static int sizeForCubeEquivalent(double e) { return std::max(1, int(std::lround(2 * e))); }

    static constexpr std::array<Layout, 1> shapeLayouts{Layout::Single};
    static constexpr std::array<Layout, 0> otherLayouts{};
    // N x N is also a sphere map: an octahedral map is only read as one when --from says so.
    static constexpr bool detectedByShape = false;
    static Layout defaultLayout(bool) { return Layout::Single; }
    static constexpr std::array<std::string_view, 0> faceNames{};
    static constexpr const char* shapes = "an octahedral map is N x N";
    static constexpr const char* singleShape = "N x N (square)";
};

}  // namespace envmap::octahedral
