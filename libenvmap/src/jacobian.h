// Local measures of each mapping (internal): the solid-angle density dOmega/(du dv) and how
// many texels per radian a face has along its densest and sparsest directions. They decide
// the area filter's weights and how finely it subdivides an output texel.
//
// Derivations (u, v in [0,1], X, Y the disk coordinates, rho^2 = X^2 + Y^2):
//   cube      gnomonic: a = 2u-1, b = 2v-1, dOmega = da db / (1+a^2+b^2)^(3/2)
//             -> 4 / (1+r^2)^(3/2); stretch radial (1+r^2), tangential sqrt(1+r^2).
//   lat-long  dOmega = cos(lat) dlat dlon = 2 pi^2 cos(lat) du dv; texels per radian
//             w / (2 pi cos(lat)) along a parallel, h / pi along a meridian.
//   sphere    rho = sin(theta/2) is Lambert's azimuthal equal-area projection scaled by 1/2:
//             dOmega = 4 dX dY = 16 du dv inside the disk; radially dtheta = 2 drho / cos(theta/2),
//             tangentially rho dphi = sin(theta) dphi / (2 cos(theta/2)).
//   paraboloid stereographic (X = tan(theta/2)): conformal, dOmega = 4 dX dY / (1+rho^2)^2
//             = 16 du dv / (1+rho^2)^2, dX/dtheta = (1+rho^2)/2.
#pragma once

#include "envmap/envmap.h"

#include <algorithm>
#include <cmath>

namespace envmap::detail {

inline double solidAngleDensity(Format f, double u, double v) {
    switch (f) {
        case Format::Cube: {
            const double a = 2 * u - 1, b = 2 * v - 1, q = 1 + a * a + b * b;
            return 4.0 / (q * std::sqrt(q));
        }
        case Format::LatLong: return 2 * kPi<double> * kPi<double> * std::cos(kPi<double> * (0.5 - v));
        case Format::Sphere: {
            const double X = 2 * u - 1, Y = 1 - 2 * v;
            return X * X + Y * Y <= 1.0 ? 16.0 : 0.0;
        }
        case Format::Paraboloid: {
            const double X = 2 * u - 1, Y = 1 - 2 * v, r2 = X * X + Y * Y;
            return r2 <= 1.0 ? 16.0 / ((1 + r2) * (1 + r2)) : 0.0;
        }
    }
    return 0.0;
}

struct TexelDensity {
    double maxPerRad, minPerRad;  // texels per radian along the densest / sparsest direction
};

inline TexelDensity texelDensity(Format f, int w, int h, double u, double v) {
    switch (f) {
        case Format::Cube: {
            const double a = 2 * u - 1, b = 2 * v - 1, q = 1 + a * a + b * b;
            return {0.5 * w * q, 0.5 * w * std::sqrt(q)};
        }
        case Format::LatLong: {
            const double c = std::max(std::cos(kPi<double> * (0.5 - v)), 1e-12);
            const double along = w / (2 * kPi<double> * c), across = h / kPi<double>;
            return {std::max(along, across), std::min(along, across)};
        }
        case Format::Sphere: {
            const double X = 2 * u - 1, Y = 1 - 2 * v;
            const double c = std::sqrt(std::max(1e-24, 1.0 - std::min(1.0, X * X + Y * Y)));  // cos(theta/2)
            return {0.25 * w / c, 0.25 * w * c};
        }
        case Format::Paraboloid: {
            const double X = 2 * u - 1, Y = 1 - 2 * v, r2 = X * X + Y * Y;
            const double d = 0.25 * w * (1 + r2);
            return {d, d};
        }
    }
    return {1, 1};
}

}  // namespace envmap::detail
