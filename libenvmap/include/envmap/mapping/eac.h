// Equi-angular cube map (EAC): the six faces of the cube map (mapping/cube.h: the same face
// order, orientation and cross layouts), each sampled uniformly in angle instead of in the
// tangent of the angle.
//
// Source: Google, "Bringing pixels front and center in VR video", 2017, and the equi-angular
// cube map of YouTube's Spherical Video V2 RFC (projection `equirect`/`cubemap`, with
// ffmpeg's v360 `eac`). With the cube's face coordinates sc/|ma| = s and tc/|ma| = t in
// [-1, 1] (the GL table), the EAC face coordinates are the angles
//
//     a = (4 / pi) atan(s),   b = (4 / pi) atan(t),   u = (a + 1) / 2, v = (b + 1) / 2
//
// and back s = tan(pi a / 4). Along each face axis texels span equal angles (pi / 2N on the
// face's centre lines). Where two faces meet the angle continues linearly across the edge,
// so the texel beyond an edge is exactly the neighbour's edge texel along the edge's normal.
//
// Solid angle: the gnomonic element ds dt / (1 + s^2 + t^2)^(3/2) with ds = (pi/2)(1 + s^2) du:
//     dOmega / (du dv) = (pi/2)^2 (1 + s^2)(1 + t^2) / (1 + s^2 + t^2)^(3/2).
// A texel is still a geodesic quadrilateral (its edges are great circles: lines of the face
// plane), so its solid angle is the cube's van Oosterom-Strackee pair of triangles with
// corners at s = tan(pi a / 4); the widths tan(x1) - tan(x0) = sin(x1 - x0) / (cos x0 cos x1)
// with x1 - x0 from the integers, so nothing cancels (solid_angle.h). Per unit of (u, v) the
// density is (pi/2)^2 (q + s^2 t^2) / q^(3/2), q = 1 + s^2 + t^2: largest at a face centre
// ((pi/2)^2), smallest at the middle of an edge ((pi/2)^2 / sqrt 2; a corner has
// (pi/2)^2 4 / 3^(3/2)), so the ratio of the largest texel to the smallest tends to sqrt 2
// ~ 1.41, against the cube's 3 sqrt 3 ~ 5.20 (centre to corner).
#pragma once

#include "envmap/mapping/common.h"
#include "envmap/mapping/cube.h"
#include "envmap/mapping/solid_angle.h"

#include <array>

namespace envmap::eac {

// direction -> (face, u, v). d need not be normalised. The face angles are atan2 of the
// table coordinates (no quotient rounded first); |sc| <= ma keeps them within pi/4, and the
// clamp keeps (u, v) in [0, 1] against the last ulp of 4/pi.
template <class T> FaceUV<T> toFace(Vec3<T> d) {
    const cube::FaceAxes<T> f = cube::faceAxes(d);
    if (f.ma == T(0)) return {cube::PosX, T(0.5), T(0.5)};
    const T k = T(4) / kPi<T>;
    const T a = std::clamp(k * std::atan2(f.sc, f.ma), T(-1), T(1));
    const T b = std::clamp(k * std::atan2(f.tc, f.ma), T(-1), T(1));
    return {f.face, (a + T(1)) * T(0.5), (b + T(1)) * T(0.5)};
}

// (face, u, v) -> a vector in its direction: with face angles x = pi a / 4, y = pi b / 4 the
// face point (tan x, tan y, 1) scaled by cos x cos y. Unlike the tangents it is defined past
// the face's edges (|x| >= pi/2 included): there the angles continue over the neighbouring
// faces, so a texel beyond an edge lies where the equal-angle spacing continues.
template <class T> Vec3<T> extendedPoint(int face, T u, T v) {
    const T x = kPi<T> / T(4) * (T(2) * u - T(1)), y = kPi<T> / T(4) * (T(2) * v - T(1));
    const T cx = std::cos(x), cy = std::cos(y);
    return cube::pointOfFaceCoordinates(face, std::sin(x) * cy, cx * std::sin(y), cx * cy);
}

template <class T> Vec3<T> toDirection(int face, T u, T v) { return glm::normalize(extendedPoint(face, u, v)); }

// The tangent coordinate s = tan(pi a / 4) of the face coordinate a = 2u - 1.
inline double tangentOfAngle(double a) { return std::tan(0.25 * kPi<double> * a); }

// The Jacobian of the direction with respect to the face angles (a, b): the gnomonic one of
// (s, t) times diag(ds/da, dt/db), ds/da = (pi/4)(1 + s^2). Its squared Frobenius norm and
// determinant, per unit of a.
struct Jacobian {
    double frobenius2, det;
};
inline Jacobian jacobian(double u, double v) {
    const double s = tangentOfAngle(2 * u - 1), t = tangentOfAngle(2 * v - 1);
    const double q = 1 + s * s + t * t;
    const double al = 0.25 * kPi<double> * (1 + s * s), be = 0.25 * kPi<double> * (1 + t * t);
    return {(al * al * (1 + t * t) + be * be * (1 + s * s)) / (q * q), al * be / (q * std::sqrt(q))};
}

// Every fact of the format in one place (envmap/formats.h lists the formats).
struct Mapping : SquareFaces {
    static constexpr Format format = Format::Eac;
    static constexpr std::array<std::string_view, 2> names{"eac", "equiangular-cube"};
    static constexpr const char* label = "EAC";  // for plots and tables
    static constexpr int faces = cube::kFaces;
    static constexpr bool disk = false;
    static constexpr Seams seams = Seams::CubeEdges;
    static constexpr const char* exrEnvmap = "";  // OpenEXR has no equi-angular cube
    static constexpr bool rowsAlike = false;

    static constexpr int smallestLevel = 2;

    template <class T> static FaceUV<T> toFace(Vec3<T> d) { return eac::toFace(d); }
    template <class T> static Vec3<T> toDirection(int face, T u, T v) { return eac::toDirection(face, u, v); }
    template <class T> static Vec3<T> extendedPoint(int face, T u, T v) { return eac::extendedPoint(face, u, v); }
    template <class T> static bool inDomain(T u, T v) { return cube::inDomain(u, v); }

    // dOmega / (du dv) = 4 det (a = 2u - 1): header comment.
    static double solidAngleDensity(double u, double v) { return 4.0 * jacobian(u, v).det; }
    static TexelDensity texelDensity(int w, int, double u, double v) {
        const Jacobian j = jacobian(u, v);
        return densityFromJacobian(j.frobenius2, j.det, w);
    }
    static double texelSolidAngle(Grid g, int size, int x, int y) { return eac::texelSolidAngle(g, size, x, y); }
    // At a face centre a texel spans (pi / 2) / N radians.
    static double centreTexelAngle(int size) { return 0.5 * kPi<double> / size; }

    // N texels span 90 degrees along a face's centre line, as on the cube: the same size.
    static double cubeEquivalent(int size) { return size; }
    static int sizeForCubeEquivalent(double e) { return std::max(1, int(std::lround(e))); }

    // The cube's layouts (GL face orientation) and ffmpeg's padded 3x2 frame, never detected
    // from the shape alone: a 4:3 image is a cube map unless the file's envmap:format tag or
    // --from says eac. OpenEXR's cube layout is left out: its envmap attribute would tell
    // readers it is a cube.
    static constexpr std::array<Layout, 5> shapeLayouts{Layout::HCross, Layout::VCross, Layout::HStrip, Layout::VStrip,
                                                        Layout::Eac3x2};
    static constexpr std::array<Layout, 1> otherLayouts{Layout::Separate};
    static constexpr bool detectedByShape = false;
    static Layout defaultLayout(bool) { return Layout::HCross; }
    static constexpr std::array<std::string_view, 6> faceNames = cube::Mapping::faceNames;
    static constexpr std::array<std::array<std::string_view, 6>, 4> faceNamings = cube::Mapping::faceNamings;
    static constexpr const char* shapes =
        "an equi-angular cube map is 4N x 3N (hcross), 3N x 4N (vcross), 6N x N (hstrip), N x 6N (vstrip), "
        "(3N + 4) x (2N + 8) (eac3x2: YouTube's and ffmpeg's) or six N x N files named with '%'";
};

}  // namespace envmap::eac
