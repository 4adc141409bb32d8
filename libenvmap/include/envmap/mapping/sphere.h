// Sphere map (GL_SPHERE_MAP, "mirror ball"): the picture of a perfectly reflecting sphere
// seen by an orthographic viewer looking down -Z. The map's local frame is the eye frame;
// a rotation (ConvertOptions::rotation, `--rotate`) places the viewer anywhere.
//
// Source: OpenGL 2.1 specification, section 2.11.4 "Generating Texture Coordinates"
// (GL_SPHERE_MAP), and the GL 4.5 compatibility profile, section 12.1.3:
//     r = u - 2 n (n . u)                      reflection of the eye vector u about n
//     m = 2 sqrt(rx^2 + ry^2 + (rz + 1)^2)
//     s = rx / m + 1/2,   t = ry / m + 1/2
// Without the factor 2 in m, s and t would span [-1/2, 3/2] and only the middle half of the
// image would be addressed; r = 2 (n.u) n - u is the negated reflection. Both slips are
// common in course material; the tests pin the specification's form.
//
// Derivation of the inverse: the disk point (X, Y) = (2s - 1, 2t - 1) is the sphere normal
// n = (X, Y, sqrt(1 - X^2 - Y^2)); reflecting the view ray (0, 0, -1) about it gives
//     r = (2 X sqrt(1 - rho^2), 2 Y sqrt(1 - rho^2), 1 - 2 rho^2),   rho^2 = X^2 + Y^2.
// Writing theta for the angle between r and +Z, rho = sin(theta / 2): the map is
// equidistant in sin(theta/2), so the centre is +Z (towards the viewer) and the whole rim
// rho = 1 is the single direction -Z (the direction the viewer looks in, hidden behind the
// ball). That direction is singular: toFace maps it, and anything within rounding of it, to
// the rim point (u, v) = (1, 1/2) without producing NaN.
//
//           v = 0  (+Y)
//          .-'''-.             u right = +X, v down = -Y (image top is +Y, as in a photo
//        /  +Y    \            of a mirror ball). GL's t = 1 - v: images are stored top row
//   -X  |   +Z     |  +X       first, so the shader flips nothing and uses (u, v) directly.
//        \  -Y    /
//          '-...-'             outside the disk: not in the domain (see EnvMap guard fill)
//           v = 1  (-Y)
#pragma once

#include "envmap/mapping/common.h"
#include "envmap/mapping/solid_angle.h"

#include <array>

namespace envmap::sphere {

// direction -> (u, v). d need not be normalised; zero and non-finite vectors give the centre.
template <class T> FaceUV<T> toFace(Vec3<T> d) {
    auto n = safeNormalize(d);
    if (!n) return {};
    const Vec3<T> r = *n;
    T X, Y;
    if (r.z >= T(0)) {
        // Far from the singularity: the specification's formula, with 2 sqrt(2 (1 + rz))
        // equal to m for a unit vector.
        const T m = T(2) * std::sqrt(T(2) * (T(1) + r.z));
        X = T(2) * r.x / m;
        Y = T(2) * r.y / m;
    } else {
        // Near -Z, 1 + rz cancels. rho = sin(theta/2) = sqrt((1 - rz) / 2) has no
        // cancellation there, and the in-disk direction is (rx, ry) / hypot(rx, ry).
        // (rx, ry) are rescaled first: denormal components keep their ratio.
        const T rho = std::sqrt((T(1) - r.z) * T(0.5));
        const T s = std::max(std::abs(r.x), std::abs(r.y));
        if (s == T(0)) { X = T(1); Y = T(0); }  // exactly -Z: one defined point of the rim
        else {
            const T a = r.x / s, b = r.y / s, h = std::hypot(a, b);
            X = rho * (a / h);
            Y = rho * (b / h);
        }
    }
    return {0, (X + T(1)) * T(0.5), (T(1) - Y) * T(0.5)};
}

// Disk coordinates (X, Y) in [-1,1]^2 of image coordinates (u, v).
template <class T> constexpr Vec2<T> toDisk(T u, T v) { return {T(2) * u - T(1), T(1) - T(2) * v}; }

template <class T> constexpr bool inDomain(T u, T v) {
    const Vec2<T> p = toDisk(u, v);
    return p.x * p.x + p.y * p.y <= T(1);
}

// (u, v) -> unit direction. Outside the disk, the radius is clamped to 1, which gives -Z:
// the value the rim converges to.
template <class T> Vec3<T> toDirection(T u, T v) {
    const Vec2<T> p = toDisk(u, v);
    const T rho2 = std::min(T(1), p.x * p.x + p.y * p.y);
    const T nz = std::sqrt(T(1) - rho2);
    Vec3<T> r{T(2) * p.x * nz, T(2) * p.y * nz, T(1) - T(2) * rho2};
    return glm::normalize(r);  // removes the last ulp of drift so that |r| = 1
}

// Every fact of the format in one place (envmap/formats.h lists the formats).
struct Mapping : SquareFaces {
    static constexpr Format format = Format::Sphere;
    static constexpr std::array<std::string_view, 2> names{"sphere", "mirrorball"};
    static constexpr const char* label = "sphere";  // for plots and tables
    static constexpr int faces = 1;
    static constexpr bool disk = true;  // the domain is the unit disk of toDisk
    static constexpr Seams seams = Seams::DiskRimPoint;
    // The value of OpenEXR's `envmap` attribute for this format ("" where ImfEnvmap has none).
    static constexpr const char* exrEnvmap = "";
    static constexpr bool rowsAlike = false;


    // The smallest level of a mip chain (4 texels across).
    static constexpr int smallestLevel = 4;

    template <class T> static FaceUV<T> toFace(Vec3<T> d) { return sphere::toFace(d); }
    template <class T> static Vec3<T> toDirection(int, T u, T v) { return sphere::toDirection(u, v); }
    template <class T> static bool inDomain(T u, T v) { return sphere::inDomain(u, v); }

    // Lambert's equal-area projection scaled by 1/2: dOmega = 4 dX dY = 16 du dv in the disk.
    static double solidAngleDensity(double u, double v) {
        const Vec2d p = toDisk(u, v);
        return p.x * p.x + p.y * p.y <= 1.0 ? 16.0 : 0.0;
    }
    // Radially dtheta = 2 drho / cos(theta/2), tangentially rho dphi = sin(theta) dphi / (2 cos(theta/2)).
    static TexelDensity texelDensity(int w, int, double u, double v) {
        const Vec2d p = toDisk(u, v);
        const double c = std::sqrt(std::max(1e-24, 1.0 - std::min(1.0, p.x * p.x + p.y * p.y)));  // cos(theta/2)
        return {0.25 * w / c, 0.25 * w * c};
    }
    static double texelSolidAngle(Grid g, int size, int x, int y) { return sphere::texelSolidAngle(g, size, x, y); }
    // At the centre rho = sin(theta/2) moves 2/N per texel, so theta moves 4/N.
    static double centreTexelAngle(int size) { return 4.0 / size; }
    // Radial over tangential scale where 1 - rho^2 = oneMinusRho2 (solid_angle.h).
    static double anisotropyFromOneMinusRho2(double oneMinusRho2) {
        return sphere::anisotropyFromOneMinusRho2(oneMinusRho2);
    }

    static double cubeEquivalent(int size) { return size / 2.0; }
    static int sizeForCubeEquivalent(double e) { return std::max(1, int(std::lround(2 * e))); }

    static constexpr std::array<Layout, 1> shapeLayouts{Layout::Single};
    static constexpr std::array<Layout, 0> otherLayouts{};
    static constexpr bool detectedByShape = true;
    static Layout defaultLayout(bool) { return Layout::Single; }
    static constexpr std::array<std::string_view, 0> faceNames{};
    static constexpr const char* shapes = "a sphere map is N x N";
    static constexpr const char* singleShape = "N x N (square)";
};

}  // namespace envmap::sphere
