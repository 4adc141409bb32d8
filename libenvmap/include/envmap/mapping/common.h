// Shared pieces of the sphere parameterisations: vector types, texel grids, robust helpers.
//
// Every mapping in this folder is a pair of pure functions between unit directions and
// image coordinates (u, v) in [0,1]^2 of one face, plus a domain test. Conventions that
// hold for all of them (drawn in docs/conventions.md):
//
//   * World frame: right-handed, +Y up. The "front" of a lat-long map is +Z.
//   * Images are stored top row first. u grows to the right (column), v grows DOWN (row).
//     Face images are uploaded to OpenGL as stored (no flip), so for a cube face v is GL's t;
//     for 2D formats GL's t = v as well, because the shaders use the same (u, v) formulas.
//   * Texel (i, j) of an n x m face has its centre at u = gridCentre(i, n), v = gridCentre(j, m).
//     Two grids exist:
//       Grid::Cell — texel EDGES lie on the domain boundary, centres at (i + 1/2) / n.
//                    OpenGL textures, and our default for every format.
//       Grid::Node — texel CENTRES lie on the boundary, centres at i / (n - 1).
//                    OpenEXR's ImfEnvmap (LatLongMap and CubeMap both use (size - 1) spans),
//                    so EXR files whose `envmap` attribute is set are read and written with it.
//   * The mappings are templates on the scalar (float or double) so the same code serves the
//     CPU conversion (double), the tests and the GLSL mirror in shaders/mapping/*.glsl.
#pragma once

#include "envmap/export.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>

namespace envmap {

template <class T> using Vec2 = glm::vec<2, T, glm::defaultp>;
template <class T> using Vec3 = glm::vec<3, T, glm::defaultp>;
using Vec3d = Vec3<double>;
using Vec3f = Vec3<float>;
using Vec2d = Vec2<double>;
using Vec2f = Vec2<float>;
using Mat3d = glm::dmat3;

template <class T> inline constexpr T kPi = T(3.141592653589793238462643383279502884L);

// Where texel centres sit on a face (see the header comment).
enum class Grid : std::uint8_t { Cell, Node };

// The formats: each is one header of this folder whose `Mapping` struct holds every fact of
// the format (envmap/formats.h lists them and turns a runtime Format into that type).
enum class Format : std::uint8_t { Cube, LatLong, Sphere, Paraboloid, OctahedralEqualArea, Octahedral, Eac };

// How the faces of a map sit in one or more files (layout.h packs and unpacks them). Which
// layouts suit a format is one of the format's facts (Mapping::layouts).
enum class Layout : std::uint8_t {
    Auto,        // detect from the file (EXR envmap attribute, then aspect ratio)
    Single,      // lat-long or sphere: one image
    SideBySide,  // paraboloid: front | back in one 2:1 image (default for paraboloids)
    Separate,    // one file per face: '%' in the name becomes +X..-Z or front/back
    HCross,      // cube: 4x3 horizontal cross   (default for non-EXR cube files)
    VCross,      // cube: 3x4 vertical cross (-Z below -Y, turned 180 degrees)
    HStrip,      // cube: 6x1 strip, +X -X +Y -Y +Z -Z, GL orientation
    VStrip,      // cube: 1x6 strip, GL orientation
    ExrCube,     // cube: OpenEXR's 1x6 strip with ImfEnvmap CubeMap face orientation and
                 // Grid::Node; written with envmap = cube (default for EXR cube files)
    Eac3x2,      // eac: the 3x2 frame of YouTube's equi-angular cube as ffmpeg's v360 writes
                 // it, (3N + 4) x (2N + 8) with two texels of padding around each face row
};

// How the faces of a Layout::Separate set are named in its file names (a '%' in the path
// becomes the face's name): a format's `faceNamings` rows, in this order. Signed: +X..-Z
// (exrenvmap's); Short: px nx py ny pz nz (three.js); Long: posx negx ..; Words: right left
// top bottom front back. A format with one set of names (the paraboloid's front, back) uses
// it for every naming.
enum class FaceNaming : std::uint8_t { Signed, Short, Long, Words };

// How a format's faces continue past their edges and rims: which reconstruction rule the
// sampler (sampler.h) and its GLSL mirror apply there.
enum class Seams : std::uint8_t {
    CubeEdges,     // each edge continues on the adjacent face; three faces meet at a corner
    Wrap,          // columns wrap around; a row continues over the pole half a turn on
    DiskRimPoint,  // one disk whose whole rim is one direction: guards, and a blend to the rim's mean
    DiskHalves,    // two disks sharing their rim: guards from the other half, and a blend across it
    OctahedralFold,  // one square folded onto itself: each half edge continues on the other half
                     // of the same edge, mirrored; the four corners are one point
};

// Width and height of one face.
struct FaceDims {
    int width, height;
};

// The size rule of formats whose faces are N x N for --size N (a base of their Mapping).
struct SquareFaces {
    static FaceDims dims(int size) { return {size, size}; }
    static bool validSize(int) { return true; }
    static constexpr const char* sizeRule = "";
};

// Texels per radian of a face along its densest and sparsest directions at a point: how
// finely the area filter subdivides a footprint.
struct TexelDensity {
    double maxPerRad, minPerRad;
};

// The densities of a face w texels across whose direction moves by the singular values
// sigma_max >= sigma_min radians per unit of s = 2u - 1, given through the Jacobian's squared
// Frobenius norm f = sigma_max^2 + sigma_min^2 and its determinant det = sigma_max sigma_min
// (one texel is 2 / w of s).
inline TexelDensity densityFromJacobian(double f, double det, int w) {
    const double disc = std::sqrt(std::max(0.0, f * f - 4.0 * det * det));
    const double big = std::sqrt(0.5 * (f + disc)), small = det / std::max(big, 1e-300);
    return {0.5 * w / std::max(small, 1e-300), 0.5 * w / std::max(big, 1e-300)};
}

// glm::normalize of v[0 .. n), in place and to the bit (SIMD lanes where built with Highway).
ENVMAP_API void normalizeRows(int n, Vec3d* v);

ENVMAP_API std::string_view toString(Grid g);
ENVMAP_API std::optional<Grid> parseGrid(std::string_view s);

// Continuous coordinate of texel i's centre on an n-texel axis.
template <class T> constexpr T gridCentre(Grid g, int i, int n) {
    if (g == Grid::Cell) return (T(i) + T(0.5)) / T(n);
    return n > 1 ? T(i) / T(n - 1) : T(0.5);
}

// Continuous coordinate -> "texel space" where texel centres are at integers 0..n-1.
template <class T> constexpr T gridToTexel(Grid g, T u, int n) {
    if (g == Grid::Cell) return u * T(n) - T(0.5);
    return n > 1 ? u * T(n - 1) : T(0);
}

// Continuous coordinates of the edges of texel i (for solid-angle integration). For the
// node grid the texel's footprint is clipped to [0,1]: the boundary texels are half texels.
template <class T> constexpr Vec2<T> gridTexelBounds(Grid g, int i, int n) {
    if (g == Grid::Cell) return {T(i) / T(n), T(i + 1) / T(n)};
    if (n <= 1) return {T(0), T(1)};
    T c = T(i) / T(n - 1), h = T(0.5) / T(n - 1);
    return {c - h < T(0) ? T(0) : c - h, c + h > T(1) ? T(1) : c + h};
}

// Normalises v; a zero, denormal-only or non-finite vector gives std::nullopt.
template <class T> std::optional<Vec3<T>> safeNormalize(Vec3<T> v) {
    if (!(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z))) return std::nullopt;
    T m = std::max(std::abs(v.x), std::max(std::abs(v.y), std::abs(v.z)));
    if (!(m > T(0))) return std::nullopt;
    v /= m;  // rescale first so that tiny (denormal) and huge inputs normalise exactly
    return v / std::sqrt(glm::dot(v, v));
}

// The octahedral maps (mapping/octahedral.h, mapping/octahedral_equal_area.h) fold the
// square [0,1]^2 onto itself across every edge: (u, -e) is (1 - u, e), (-e, v) is (e, 1 - v),
// and likewise at u = 1 and v = 1 (pbrt-v4's WrapEqualAreaSquare), so a texel row or column
// beyond an edge is the first row or column read backwards, and the four corners are the
// same point. This brings (u, v) within one square width of the domain back into it.
template <class T> constexpr Vec2<T> foldOctahedralSquare(T u, T v) {
    if (u < T(0)) { u = -u; v = T(1) - v; }
    else if (u > T(1)) { u = T(2) - u; v = T(1) - v; }
    if (v < T(0)) { u = T(1) - u; v = -v; }
    else if (v > T(1)) { u = T(1) - u; v = T(2) - v; }
    return {u, v};
}

// The eight triangles of the octahedral square (s = 2u - 1, t = 2v - 1: the quadrant and the
// side of the diamond |s| + |t| = 1), on each of which the octahedral maps are smooth; they
// have kinks along the axes and the diamond.
template <class T> constexpr int octahedralPiece(T u, T v) {
    const T s = T(2) * u - T(1), t = T(2) * v - T(1);
    return (s < T(0) ? 1 : 0) + (t < T(0) ? 2 : 0) + ((s < T(0) ? -s : s) + (t < T(0) ? -t : t) > T(1) ? 4 : 0);
}

// The octahedral maps' frame (X, Y, Z) is pbrt-v4's light space, Z up: an `imagemap`
// infinite light reads our output as pbrt's `imgtool makeequiarea` writes it from the same
// lat-long file. pbrt's lat-long is (u, v) = (phi / 2 pi, theta / pi) about Z with
// phi = atan2(Y, X) (pbrt-v4 src/pbrt/cmd/imgtool.cpp, makeequiarea); ours is OpenEXR's
// (latlong.h). Equating the two gives (X, Y, Z) = (-z, x, y): our +Y (up) is Z, the centre of
// the square; our -Y is its four corners. (It is a reflection: pbrt's lat-long reads the
// other way round from OpenEXR's.)
template <class T> constexpr Vec3<T> toOctahedralFrame(Vec3<T> d) { return {-d.z, d.x, d.y}; }
template <class T> constexpr Vec3<T> fromOctahedralFrame(Vec3<T> p) { return {p.y, p.z, -p.x}; }

}  // namespace envmap

namespace envmap {

// A point on one face of a map: face index (0 for single-image formats) and (u, v) in [0,1]^2.
template <class T> struct FaceUV {
    int face = 0;
    T u = T(0.5), v = T(0.5);
};

}  // namespace envmap
