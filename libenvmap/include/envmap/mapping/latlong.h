// Latitude-longitude (equirectangular) map, 2:1, following OpenEXR's LatLongMap exactly.
//
// Source: OpenEXR, src/lib/OpenEXR/ImfEnvmap.{h,cpp}, namespace LatLongMap:
//     latitude  = asin(y)          in [-pi/2, pi/2], +pi/2 at the top row
//     longitude = atan2(x, z)      in [-pi, pi],     0 at the image centre
//     direction = (sin(lon) cos(lat), sin(lat), cos(lon) cos(lat))
//     u = 1/2 - lon / (2 pi),  v = 1/2 - lat / pi
//
//        u = 0          u = 1/4        u = 1/2        u = 3/4         u = 1
//   v=0  +---------------------------- +Y (north pole) ----------------------+
//        |                |              |              |                 |
//        |   -Z (back)    |     +X       |   +Z (front) |      -X         |  -Z
//        |  lon = +pi     |  lon=+pi/2   |   lon = 0    |   lon = -pi/2   |  lon = -pi
//        |                |              |              |                 |
//   v=1  +---------------------------- -Y (south pole) ----------------------+
//
// Seen from inside the sphere looking at +Z with +Y up, +X is on the left, so the image
// reads the right way round (text in a panorama is not mirrored). The +-180 degree seam is
// the left/right image edge, at -Z.
//
// Texel grid: with Grid::Cell (our default) texel EDGES lie on the poles and the seam: the
// first row is centred pi/(2H) below the pole and no texel is duplicated. OpenEXR instead
// divides by (width - 1) and (height - 1): texel CENTRES lie on the poles (every texel of the
// first and last rows is the pole) and the first and last columns are both the seam.
// That is Grid::Node, used whenever an EXR's `envmap` attribute says latlong.
#pragma once

#include "envmap/mapping/common.h"

namespace envmap::latlong {

// direction -> (u, v). Poles give u = 1/2 (longitude 0, as OpenEXR); the zero vector and
// non-finite vectors give the image centre. On the seam (x = 0, z < 0) the sign of x picks
// the edge: +0 -> u = 0, -0 -> u = 1 (atan2's convention); both are the same direction.
template <class T> FaceUV<T> toFace(Vec3<T> d) {
    if (!(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z))) return {};
    // Scale by the power of two nearest the largest component (exact): denormal components
    // keep their bits through hypot, and huge ones cannot overflow.
    const T m = std::max(std::abs(d.x), std::max(std::abs(d.y), std::abs(d.z)));
    if (m > T(0)) {
        int e;
        std::frexp(m, &e);
        d = Vec3<T>(std::ldexp(d.x, -e), std::ldexp(d.y, -e), std::ldexp(d.z, -e));
    }
    const T r = std::hypot(d.x, d.z);
    if (r == T(0) && d.y == T(0)) return {};
    // atan2(y, r) instead of asin(y/|d|): full precision near the poles, no normalisation.
    const T lat = std::atan2(d.y, r);
    const T lon = (r == T(0)) ? T(0) : std::atan2(d.x, d.z);
    return {0, T(0.5) - lon / (T(2) * kPi<T>), T(0.5) - lat / kPi<T>};
}

template <class T> Vec3<T> toDirection(T u, T v) {
    const T lon = T(2) * kPi<T> * (T(0.5) - u);
    const T lat = kPi<T> * (T(0.5) - v);
    const T cl = std::cos(lat);
    return {std::sin(lon) * cl, std::sin(lat), std::cos(lon) * cl};
}

template <class T> constexpr bool inDomain(T u, T v) {
    return u >= T(0) && u <= T(1) && v >= T(0) && v <= T(1);
}

}  // namespace envmap::latlong
