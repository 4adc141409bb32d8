// Cube map: six faces +X, -X, +Y, -Y, +Z, -Z, exactly as OpenGL samples a cube texture.
//
// Source: OpenGL 4.5 core specification, section 8.13 "Cube Map Texture Selection",
// table 8.19. The major axis is the component of largest magnitude; then
//
//     face  major   sc    tc    ma           s = (sc / |ma| + 1) / 2
//     +X    +rx    -rz   -ry    rx           t = (tc / |ma| + 1) / 2
//     -X    -rx    +rz   -ry    rx
//     +Y    +ry    +rx   +rz    ry           (s, t) are this library's (u, v):
//     -Y    -ry    +rx   -rz    ry           u right, v down the stored face image,
//     +Z    +rz    +rx   -ry    rz           because glTexImage2D takes the first stored
//     -Z    -rz    -rx   -ry    rz           row as t = 0.
//
// Seen from the cube's centre, every face is mirrored left-right (OpenGL inherits
// RenderMan's left-handed cube convention); the faces still join up in the usual cross:
//
//              +----+
//              | +Y |                   Each face as stored (GL orientation):
//         +----+----+----+----+          +X: u -> -Z, v -> -Y    -X: u -> +Z, v -> -Y
//         | -X | +Z | +X | -Z |          +Y: u -> +X, v -> +Z    -Y: u -> +X, v -> -Z
//         +----+----+----+----+          +Z: u -> +X, v -> -Y    -Z: u -> -X, v -> -Y
//              | -Y |
//              +----+
//
// Ties (|x| = |y| etc., which the spec leaves to the implementation) go to X before Y
// before Z, like OpenEXR's ImfEnvmap and Mesa. The zero vector and non-finite vectors map to
// the centre of +X. OpenEXR's cube faces are the same faces flipped (see layout.h) and use
// Grid::Node; the mapping here is the same for both grids.
#pragma once

#include "envmap/export.h"
#include "envmap/mapping/common.h"
#include "envmap/mapping/solid_angle.h"

#include <array>
#include <vector>

namespace envmap::cube {

enum Face : int { PosX = 0, NegX = 1, PosY = 2, NegY = 3, PosZ = 4, NegZ = 5 };
inline constexpr int kFaces = 6;

// Face name as exrenvmap writes it into file names: "+X", "-X", ...
ENVMAP_API std::string_view faceName(int face);

// The face of a direction and its table coordinates sc, tc and |ma| (ma = 0: the zero or a
// non-finite vector, given the centre of +X).
template <class T> struct FaceAxes {
    int face;
    T sc, tc, ma;
};
template <class T> FaceAxes<T> faceAxes(Vec3<T> d) {
    const T ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
    if (!(std::isfinite(ax) && std::isfinite(ay) && std::isfinite(az))) return {PosX, T(0), T(0), T(0)};
    if (ax >= ay && ax >= az) {
        if (ax == T(0)) return {PosX, T(0), T(0), T(0)};
        if (d.x > T(0)) return {PosX, -d.z, -d.y, ax};
        return {NegX, d.z, -d.y, ax};
    }
    if (ay >= az) {
        if (d.y > T(0)) return {PosY, d.x, d.z, ay};
        return {NegY, d.x, -d.z, ay};
    }
    if (d.z > T(0)) return {PosZ, d.x, -d.y, az};
    return {NegZ, -d.x, -d.y, az};
}

// direction -> (face, u, v). d need not be normalised.
template <class T> FaceUV<T> toFace(Vec3<T> d) {
    const FaceAxes<T> f = faceAxes(d);
    if (f.ma == T(0)) return {PosX, T(0.5), T(0.5)};
    // |sc|, |tc| <= ma, so the quotients lie in [-1, 1] exactly (IEEE division is monotone).
    return {f.face, (f.sc / f.ma + T(1)) * T(0.5), (f.tc / f.ma + T(1)) * T(0.5)};
}

// The point ma * (the face's axis) + sc * (its s axis) + tc * (its t axis): the inverse of
// faceAxes (with ma = 1, the point of the face whose table coordinates are sc, tc).
template <class T> Vec3<T> pointOfFaceCoordinates(int face, T sc, T tc, T ma = T(1)) {
    switch (face) {
        case PosX: return {ma, -tc, -sc};
        case NegX: return {-ma, -tc, sc};
        case PosY: return {sc, ma, tc};
        case NegY: return {sc, -ma, -tc};
        case PosZ: return {sc, -tc, ma};
        default:   return {-sc, -tc, -ma};
    }
}

// (face, u, v) -> point on the cube surface [-1,1]^3 (not normalised). The inverse of toFace.
template <class T> Vec3<T> toCubePoint(int face, T u, T v) {
    return pointOfFaceCoordinates(face, T(2) * u - T(1), T(2) * v - T(1));
}

// (face, u, v) -> unit direction.
template <class T> Vec3<T> toDirection(int face, T u, T v) {
    return glm::normalize(toCubePoint(face, u, v));
}

// Every (u, v) of a face is in the domain.
template <class T> constexpr bool inDomain(T u, T v) {
    return u >= T(0) && u <= T(1) && v >= T(0) && v <= T(1);
}

// Every fact of the format in one place (envmap/formats.h lists the formats).
struct Mapping : SquareFaces {
    static constexpr Format format = Format::Cube;
    // Names for parsing and printing; the first is the canonical one.
    static constexpr std::array<std::string_view, 2> names{"cube", "cubemap"};
    static constexpr const char* label = "cube";  // for plots and tables
    static constexpr int faces = kFaces;
    static constexpr bool disk = false;  // every (u, v) of a face is in the domain
    // Texel statistics are the same under the 8 symmetries of the square face.
    static constexpr Seams seams = Seams::CubeEdges;
    // The value of OpenEXR's `envmap` attribute for this format ("" where ImfEnvmap has none).
    static constexpr const char* exrEnvmap = "cube";
    static constexpr bool rowsAlike = false;
    // A GL cube texture samples the faces as they are (textureLod with a direction, OpenGL
    // 4.5 section 8.13): the preview uploads them as one.
    static constexpr bool glCubeTexture = true;


    // The smallest level of a mip chain (a 2 x 2 face: 45-degree texels).
    static constexpr int smallestLevel = 2;

    template <class T> static FaceUV<T> toFace(Vec3<T> d) { return cube::toFace(d); }
    // Directions of the texel centres of whole rows of a face (formats.h, RowsOf): the
    // columns' 2u - 1 once, the face's axes once per row; the same vectors as toDirection.
    class Rows {
    public:
        Rows() = default;
        Rows(const double* u, int n) { assign(u, n); }
        void assign(const double* u, int n) {
            sc_.resize(std::size_t(n));
            for (int i = 0; i < n; ++i) sc_[std::size_t(i)] = 2.0 * u[i] - 1.0;
        }
        void directions(int face, double v, Vec3d* out) const {
            switch (face) {
                case PosX: return row<PosX>(v, out);
                case NegX: return row<NegX>(v, out);
                case PosY: return row<PosY>(v, out);
                case NegY: return row<NegY>(v, out);
                case PosZ: return row<PosZ>(v, out);
                default: return row<NegZ>(v, out);
            }
        }

    private:
        template <int F> void row(double v, Vec3d* out) const {
            const double tc = 2.0 * v - 1.0;
            for (std::size_t i = 0; i < sc_.size(); ++i) out[i] = pointOfFaceCoordinates(F, sc_[i], tc);
            normalizeRows(int(sc_.size()), out);
        }
        std::vector<double> sc_;
    };
    template <class T> static Vec3<T> toDirection(int face, T u, T v) { return cube::toDirection(face, u, v); }
    // Formats with Seams::CubeEdges: a vector in the direction of (face, u, v), defined past
    // the face's edges (here the face plane continued), for the texels beyond an edge.
    template <class T> static Vec3<T> extendedPoint(int face, T u, T v) { return cube::toCubePoint(face, u, v); }
    template <class T> static bool inDomain(T u, T v) { return cube::inDomain(u, v); }

    // dOmega / (du dv): gnomonic, a = 2u-1, b = 2v-1, dOmega = da db / (1+a^2+b^2)^(3/2).
    static double solidAngleDensity(double u, double v) {
        const double a = 2 * u - 1, b = 2 * v - 1, q = 1 + a * a + b * b;
        return 4.0 / (q * std::sqrt(q));
    }
    // Radial stretch (1 + r^2), tangential sqrt(1 + r^2), over 2/w per texel at the centre.
    static TexelDensity texelDensity(int w, int, double u, double v) {
        const double a = 2 * u - 1, b = 2 * v - 1, q = 1 + a * a + b * b;
        return {0.5 * w * q, 0.5 * w * std::sqrt(q)};
    }
    static double texelSolidAngle(Grid g, int size, int x, int y) { return cube::texelSolidAngle(g, size, x, y); }
    // Angle between neighbouring texel centres at the centre of a face: 2/N of tan.
    static double centreTexelAngle(int size) { return 2.0 / size; }

    // Cube-face equivalent of a size (texels per unit of tan at a face centre), and back.
    static double cubeEquivalent(int size) { return size; }
    static int sizeForCubeEquivalent(double e) { return std::max(1, int(std::lround(e))); }

    // File layouts, in the order the aspect ratio detects them; then the others it can use.
    static constexpr std::array<Layout, 4> shapeLayouts{Layout::HCross, Layout::VCross, Layout::HStrip, Layout::VStrip};
    static constexpr std::array<Layout, 2> otherLayouts{Layout::ExrCube, Layout::Separate};
    static constexpr bool detectedByShape = true;
    static Layout defaultLayout(bool exr) { return exr ? Layout::ExrCube : Layout::HCross; }
    static constexpr std::array<std::string_view, 6> faceNames{"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
    // The names of separate face files per FaceNaming (signed, short, long, words): words name
    // the faces as seen from inside with +Y up and +Z in front (three.js, Unity).
    static constexpr std::array<std::array<std::string_view, 6>, 4> faceNamings{{
        faceNames,
        {"px", "nx", "py", "ny", "pz", "nz"},
        {"posx", "negx", "posy", "negy", "posz", "negz"},
        {"right", "left", "top", "bottom", "front", "back"},
    }};
    static constexpr const char* shapes =
        "a cube map is 4N x 3N (hcross), 3N x 4N (vcross), 6N x N (hstrip), N x 6N (vstrip, or OpenEXR's cube "
        "with its envmap attribute) or six N x N files named with '%'";
};

}  // namespace envmap::cube
