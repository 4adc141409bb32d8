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
#include "envmap/mapping/solid_angle.h"

#include <array>
#include <vector>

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

// Every fact of the format in one place (envmap/formats.h lists the formats).
struct Mapping {
    static constexpr Format format = Format::LatLong;
    static constexpr std::array<std::string_view, 3> names{"latlong", "equirect", "equirectangular"};
    static constexpr const char* label = "lat-long";  // for plots and tables
    static constexpr int faces = 1;
    static constexpr bool disk = false;
    // Every texel of a row has the same solid angle and distortion (and rows mirror about
    // the equator).
    static constexpr Seams seams = Seams::Wrap;
    // The value of OpenEXR's `envmap` attribute for this format ("" where ImfEnvmap has none).
    static constexpr const char* exrEnvmap = "latlong";
    static constexpr bool rowsAlike = true;

    // --size N is the width: N x N/2.
    static FaceDims dims(int size) { return {size, size / 2}; }
    // Why a size is invalid, or "" when it is valid.
    static constexpr const char* sizeRule = "must be even and at least 2 (the height is half the width)";
    static bool validSize(int size) { return size >= 2 && size % 2 == 0; }

    // The smallest level of a mip chain (4 texels across).
    static constexpr int smallestLevel = 4;

    template <class T> static FaceUV<T> toFace(Vec3<T> d) { return latlong::toFace(d); }
    template <class T> static Vec3<T> toDirection(int, T u, T v) { return latlong::toDirection(u, v); }
    template <class T> static bool inDomain(T u, T v) { return latlong::inDomain(u, v); }

    // dOmega = cos(lat) dlat dlon = 2 pi^2 cos(lat) du dv.
    static double solidAngleDensity(double, double v) {
        return 2 * kPi<double> * kPi<double> * std::cos(kPi<double> * (0.5 - v));
    }
    // w / (2 pi cos(lat)) texels per radian along a parallel, h / pi along a meridian.
    static TexelDensity texelDensity(int w, int h, double, double v) {
        const double c = std::max(std::cos(kPi<double> * (0.5 - v)), 1e-12);
        const double along = w / (2 * kPi<double> * c), across = h / kPi<double>;
        return {std::max(along, across), std::min(along, across)};
    }
    static double texelSolidAngle(Grid g, int size, int x, int y) { return latlong::texelSolidAngle(g, size, x, y); }
    // 2 pi / N along the equator.
    static double centreTexelAngle(int size) { return 2.0 * kPi<double> / size; }

    static double cubeEquivalent(int size) { return size / 4.0; }
    static int sizeForCubeEquivalent(double e) { return std::max(2, 2 * int(std::lround(2 * e))); }

    static constexpr std::array<Layout, 1> shapeLayouts{Layout::Single};
    static constexpr std::array<Layout, 0> otherLayouts{};
    static constexpr bool detectedByShape = true;
    static Layout defaultLayout(bool) { return Layout::Single; }
    static constexpr std::array<std::string_view, 0> faceNames{};
    static constexpr const char* shapes = "a lat-long map is 2N x N";
    static constexpr const char* singleShape = "2N x N (width twice the height)";

    // Directions of whole rows of a grid whose columns are fixed: the longitude's sine and
    // cosine once per column, the latitude's once per row (no trigonometry per texel).
    class Rows {
    public:
        Rows() = default;
        Rows(const double* u, int n) { assign(u, n); }
        // Reuses the storage for new columns.
        void assign(const double* u, int n) {
            sinLon_.resize(std::size_t(n));
            cosLon_.resize(std::size_t(n));
            for (int i = 0; i < n; ++i) {
                const double lon = 2 * kPi<double> * (0.5 - u[i]);
                sinLon_[std::size_t(i)] = std::sin(lon);
                cosLon_[std::size_t(i)] = std::cos(lon);
            }
        }
        void directions(int, double v, Vec3d* out) const {
            const double lat = kPi<double> * (0.5 - v), cl = std::cos(lat), sl = std::sin(lat);
            for (std::size_t i = 0; i < sinLon_.size(); ++i) out[i] = {sinLon_[i] * cl, sl, cosLon_[i] * cl};
        }
        // dOmega / (du dv) of the row up to a constant factor (cos(lat)), and whether the row
        // has any area (cos(lat) > 0).
        static double rowWeight(double v) { return std::cos(kPi<double> * (0.5 - v)); }

    private:
        std::vector<double> sinLon_, cosLon_;
    };
};

}  // namespace envmap::latlong
