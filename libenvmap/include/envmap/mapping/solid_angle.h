// Exact solid angle and local distortion of the texels of every mapping, as pure functions.
//
// A texel's extent on an axis is kept as integers: in the face coordinate s = 2u - 1 (or
// 2v - 1) in [-1, 1], texel i covers [a0 / d, a1 / d] (TexelSpan). Widths, mid-points and the
// radial quantities of the disk formats (d^2 - a^2 - b^2) are then exact, so nothing cancels
// however small the texel is: every texelSolidAngle below is accurate to a few ulps at any
// size (measured against a 113-bit reference: bench/accuracy/solid_angle_accuracy.h, and
// docs/sampling.md). Totals over a map are 4 pi (2 pi per paraboloid half).
//
// Derivations (s, t the face coordinates of the mapping headers; X, Y the disk coordinates):
//   cube      gnomonic projection of the face z = 1: dOmega = ds dt / (1 + s^2 + t^2)^(3/2).
//             Its antiderivative atan(s t / sqrt(1 + s^2 + t^2)) is the solid angle of the
//             rectangle [0,s] x [0,t]; the four-corner sum of it cancels catastrophically for
//             small texels (it is kept in the reference for comparison). A texel is a geodesic
//             quadrilateral on the sphere, so we split it into two spherical triangles and use
//             the triangle formula of A. van Oosterom and J. Strackee, "The Solid Angle of a
//             Plane Triangle", IEEE Trans. Biomed. Eng. BME-30(2), 1983:
//                 tan(Omega / 2) = |a . (b x c)| / (|a||b||c| + (a.b)|c| + (a.c)|b| + (b.c)|a|)
//             with a, b, c the corners on the plane z = 1. The numerator is exactly ds dt and
//             the denominator a sum of positive terms: no cancellation.
//   lat-long  dOmega = cos(lat) dlat dlon, so a texel is dlon (sin lat1 - sin lat0), evaluated
//             as dlon * 2 cos(lat_mid) sin(dlat / 2), with cos(lat_mid) = sin(colatitude_mid)
//             and the colatitude taken from the integers (exact near the poles).
//   sphere    rho = sin(theta / 2) is Lambert's azimuthal equal-area projection scaled by 1/2,
//             so dOmega = 4 dX dY inside the unit disk: a texel is 4 x area(texel ∩ disk).
//   paraboloid stereographic projection, X = tan(theta / 2) (cos, sin)(phi):
//             dOmega = 4 dX dY / (1 + X^2 + Y^2)^2 over the unit disk. Its antiderivative is
//                 G(x, y) = 1/2 [ x / sqrt(1+x^2) atan(y / sqrt(1+x^2))
//                               + y / sqrt(1+y^2) atan(x / sqrt(1+y^2)) ]
//             (d^2 G / dx dy = 1 / (1 + x^2 + y^2)^2), whose four-corner difference is
//             rewritten with the atan and sine subtraction formulas so that it does not cancel.
//   octahedral-equal-area  Clarberg's map has the constant Jacobian 4 pi: a texel is 4 pi x
//             its area in (u, v), exactly 4 pi / N^2 on the cell grid.
//   octahedral each of the square's eight triangles maps affinely onto a face of the
//             octahedron |X| + |Y| + |Z| = 1, so a texel is a planar polygon on it (the texel
//             clipped to the triangles, vertices with integer coordinates d (s, t)); its solid
//             angle is a sum of van Oosterom-Strackee triangles as for the cube. On a face
//             P . (1, 1, +-1) = d, so the triple product of three vertices is d times twice
//             their area in (s, t), exact in integers, and every vertex has the signs of its
//             octant: the denominator's dot products are non-negative. No cancellation.
//   eac       the cube's faces with corners at s = tan(pi a / 4): the same two triangles, whose
//             numerator ds dt takes each width as sin(x1 - x0) / (cos x0 cos x1), x = pi a / 4,
//             with x1 - x0 from the integers: no cancellation either.
//   Disk texels that the rim cuts are split into quadrant pieces and each piece into a
//   rectangle, a trapezoid under the chord of the rim and the circular segment over it. The
//   sphere map's pieces are closed forms; the paraboloid's trapezoid and segment are
//   integrated with 20-point Gauss-Legendre in one variable (the other integral is closed).
//   Their integrands are analytic in a Bernstein ellipse of parameter > 3 around the
//   interval, so the rule's error is below 64/15 M rho^-40 / (rho^2 - 1) < 1e-20 relative
//   (L. N. Trefethen, "Is Gauss Quadrature Better than Clenshaw-Curtis?", SIAM Review 50(1),
//   2008, theorem 4.5); tests compare against 40 points and against the 113-bit reference.
//
// Grid::Node texels on the face boundary are half texels (gridTexelBounds). Texels of a disk
// format outside the disk have solid angle 0.
#pragma once

#include "envmap/export.h"
#include "envmap/mapping/common.h"

#include <cstdint>

namespace envmap {

// Texel i of an n-texel axis covers [a0 / d, a1 / d] in s = 2u - 1 (see gridTexelBounds).
struct TexelSpan {
    std::int64_t a0 = -1, a1 = 1, d = 1;
    double lo() const { return double(a0) / double(d); }
    double hi() const { return double(a1) / double(d); }
    double width() const { return double(a1 - a0) / double(d); }
    double sum() const { return double(a0 + a1) / double(d); }
    TexelSpan mirrored() const { return {-a1, -a0, d}; }
};

constexpr TexelSpan texelSpan(Grid g, int i, int n) {
    if (g == Grid::Cell) return {2 * std::int64_t(i) - n, 2 * std::int64_t(i) + 2 - n, n};
    if (n <= 1) return {-1, 1, 1};
    const std::int64_t d = n - 1;
    const std::int64_t a0 = 2 * std::int64_t(i) - n, a1 = 2 * std::int64_t(i) + 2 - n;
    return {a0 < -d ? -d : a0, a1 > d ? d : a1, d};
}

namespace cube {
// Solid angle of the rectangle sx x sy of a face (face coordinates in [-1, 1]).
ENVMAP_API double spanSolidAngle(TexelSpan sx, TexelSpan sy);
// Texel (x, y) of an n x n face (every face has the same values, mirrored).
ENVMAP_API double texelSolidAngle(Grid g, int n, int x, int y);
// Ratio of the singular values of d(direction) / d(u, v) at face coordinates (s, t).
inline double anisotropy(double s, double t) { return std::sqrt(1.0 + s * s + t * t); }
}  // namespace cube

namespace latlong {
// Texel (x, y) of a width x width/2 map.
ENVMAP_API double texelSolidAngle(Grid g, int width, int x, int y);
// Anisotropy in texel units where cos(latitude) = cosLat: a texel spans 2 pi cosLat / wspan across
// and pi / hspan along the meridian (wspan, hspan: width, height for Grid::Cell, minus one for
// Grid::Node). For the cell grid, 1 / cosLat; +inf at a pole.
ENVMAP_API double anisotropy(Grid g, int width, double cosLat);
}  // namespace latlong

namespace sphere {
// 4 x area(texel ∩ unit disk) of the rectangle sx x sy in disk coordinates (X, Y).
ENVMAP_API double spanSolidAngle(TexelSpan sx, TexelSpan sy);
ENVMAP_API double texelSolidAngle(Grid g, int n, int x, int y);
// Radial over tangential scale: (2 / sqrt(1 - rho^2)) / (2 sqrt(1 - rho^2)). rho2 = 1 - oneMinusRho2.
inline double anisotropyFromOneMinusRho2(double oneMinusRho2) {
    return oneMinusRho2 > 0.0 ? 1.0 / oneMinusRho2 : std::numeric_limits<double>::infinity();
}
}  // namespace sphere

namespace paraboloid {
// Integral of 4 / (1 + X^2 + Y^2)^2 over the part of sx x sy inside the unit disk.
ENVMAP_API double spanSolidAngle(TexelSpan sx, TexelSpan sy);
ENVMAP_API double texelSolidAngle(Grid g, int n, int x, int y);  // the same for both halves
// The map is conformal: the Jacobian's singular values are equal everywhere.
inline constexpr double anisotropy() { return 1.0; }
}  // namespace paraboloid

namespace octahedral_equal_area {
// 4 pi x the texel's area in (u, v) = pi x its area in (s, t): the map is equal-area
// (mapping/octahedral_equal_area.h). For Grid::Cell every texel is 4 pi / n^2.
inline double spanSolidAngle(TexelSpan sx, TexelSpan sy) {
    return kPi<double> * (double((sx.a1 - sx.a0) * (sy.a1 - sy.a0)) / (double(sx.d) * double(sy.d)));
}
inline double texelSolidAngle(Grid g, int n, int x, int y) {
    return spanSolidAngle(texelSpan(g, x, n), texelSpan(g, y, n));
}
}  // namespace octahedral_equal_area

namespace octahedral {
// Solid angle of the rectangle sx x sy of the square (face coordinates in [-1, 1]).
ENVMAP_API double spanSolidAngle(TexelSpan sx, TexelSpan sy);
ENVMAP_API double texelSolidAngle(Grid g, int n, int x, int y);
}  // namespace octahedral

namespace eac {
// Solid angle of the rectangle sx x sy of a face in the face angles a = 2u - 1, b = 2v - 1.
ENVMAP_API double spanSolidAngle(TexelSpan sx, TexelSpan sy);
ENVMAP_API double texelSolidAngle(Grid g, int n, int x, int y);  // the same on every face
}  // namespace eac

// Whether texel sx x sy of a disk format lies wholly inside, partly inside (the rim cuts it:
// positive area on both sides) or wholly outside the unit disk. Exact (integer arithmetic).
enum class DiskCoverage : std::uint8_t { Inside, Partial, Outside };
ENVMAP_API DiskCoverage diskCoverage(TexelSpan sx, TexelSpan sy);

}  // namespace envmap
