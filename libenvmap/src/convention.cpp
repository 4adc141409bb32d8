#include "envmap/convention.h"

#include "envmap/error.h"

#include <cstdlib>

namespace envmap {

namespace {

constexpr Axes kSame{{1, 2, 3}};

// Each convention's formats. The derivations are in docs/conventions.md ("Conventions"); the
// rows marked "measured" are pinned against the installed tools by tests/cli/test_peers.cpp.
constexpr ConventionFormat kOpenGl[] = {
    {Format::Cube, kSame},       {Format::LatLong, kSame},    {Format::Sphere, kSame},
    {Format::Paraboloid, kSame}, {Format::OctahedralEqualArea, kSame}, {Format::Octahedral, kSame},
    {Format::Eac, kSame}};
// KTX 2.0 stores cube faces +X..-Z with the first row at t = 0 (KTXorientation "rd"), and
// Vulkan's face selection table is taken to be OpenGL's (not re-read here): OpenGL's texels.
constexpr ConventionFormat kKtx[] = {{Format::Cube, kSame}};
// Direct3D's world is left-handed (+z away from the viewer); its TextureCube face table is
// taken to be OpenGL's (not verified here), and a right-handed scene is taken to be ported by
// negating z.
constexpr ConventionFormat kDirect3d[] = {{Format::Cube, {{1, 2, -3}}}};
// OpenEXR's ImfEnvmap: LatLongMap is mapping/latlong.h, CubeMap our cube in its own layout.
constexpr ConventionFormat kOpenExr[] = {{Format::LatLong, kSame}, {Format::Cube, kSame, Layout::ExrCube}};
// ffmpeg 5.1's v360, measured with direction maps (docs/peers.md, docs/conventions.md): its
// cube (c6x1, rludfb) and ball are ours mirrored in x, its octahedron (z, -x, y), its eac and
// equirect ours.
constexpr ConventionFormat kFfmpeg[] = {{Format::LatLong, kSame},
                                        {Format::Cube, {{-1, 2, 3}}, Layout::HStrip},
                                        {Format::Sphere, {{-1, 2, 3}}},
                                        {Format::Octahedral, {{3, -1, 2}}},
                                        {Format::Eac, kSame, Layout::Eac3x2}};
// cmgen 1.9.25 (Filament), measured with direction maps: its default output (mirrored, what
// Filament's engine reads; --no-mirror skips the mirror) is our cube, and its octahedron
// (-z, y, x); its equirect input is ours.
constexpr ConventionFormat kFilament[] = {
    {Format::LatLong, kSame}, {Format::Cube, kSame}, {Format::Octahedral, {{-3, 2, 1}}}};
// three.js: CubeTexture samples vec3(-x, y, z) (flipEnvMap, "cube maps are specified in a
// left-handed coordinate system"), and equirectUv is u = atan(z, x) / 2pi + 1/2 with the
// image's top at +Y: the centre looks along +X.
constexpr ConventionFormat kThree[] = {{Format::Cube, {{-1, 2, 3}}}, {Format::LatLong, {{3, 2, -1}}}};
// Unity: world (-x, y, z) (UnityGLTF's CoordinateSpaceConversionScale); texCUBE with Unity's
// world direction (the GPU's face table); Skybox/Panoramic's ToRadialCoords
// u = 1/2 - atan2(z, x) / 2pi: the centre looks along Unity's +X.
constexpr ConventionFormat kUnity[] = {{Format::Cube, {{-1, 2, 3}}}, {Format::LatLong, {{-3, 2, 1}}}};
// Unreal: world (x, z, y) (Epic's glTF exporter, FGLTFCoreUtilities::ConvertVector); a
// TextureCube sampled with Unreal's world direction (the GPU's face table). Not checked
// against Epic's source; its long-lat import is not defined here.
constexpr ConventionFormat kUnreal[] = {{Format::Cube, {{1, 3, 2}}}};
// Blender: world (x, -z, y) (glTF-Blender-IO's Y-up to Z-up); Cycles'
// direction_to_equirectangular u = 1/2 - atan2(y, x) / 2pi, v = 1 - acos(z) / pi (image
// bottom-up): the centre looks along Blender's +X; direction_to_mirrorball is our sphere map
// seen from Blender's front (looking along +Y).
constexpr ConventionFormat kBlender[] = {{Format::LatLong, {{3, 2, -1}}}, {Format::Sphere, kSame}};
// pbrt-v4: its infinite lights' frame (X, Y, Z) = (-z, x, y) is the one mapping/latlong.h and
// mapping/octahedral_equal_area.h were equated with (imgtool makeequiarea, ImageInfiniteLight).
constexpr ConventionFormat kPbrt[] = {{Format::OctahedralEqualArea, kSame}, {Format::LatLong, kSame}};

constexpr ConventionFacts kConventions[] = {
    {Convention::OpenGl, "OpenGL 4.5", "+Y", true, kSame, std::nullopt, FaceNaming::Signed, kOpenGl,
     "OpenGL 4.5 core, 8.13 table 8.19; OpenEXR ImfEnvmap for the lat-long (mapping/*.h)"},
    {Convention::OpenGlKtx, "Khronos KTX 2.0 / Vulkan", "+Y", true, kSame, Grid::Cell, FaceNaming::Signed, kKtx,
     "KTX 2.0 (cube faces +X..-Z, KTXorientation rd); Vulkan's face table as OpenGL's is not verified here"},
    {Convention::Direct3d, "Direct3D", "+Y", false, {{1, 2, -3}}, Grid::Cell, FaceNaming::Signed, kDirect3d,
     "Microsoft, How to: Move and Target the Camera (left-handed world); the face table as OpenGL's and the "
     "port by negating z are not verified here"},
    {Convention::OpenExr, "OpenEXR (exrenvmap)", "+Y", true, kSame, Grid::Node, FaceNaming::Signed, kOpenExr,
     "OpenEXR ImfEnvmap.cpp (LatLongMap, CubeMap); measured with exrenvmap 3.1.5 (docs/peers.md)"},
    {Convention::Ffmpeg, "ffmpeg v360", "+Y", true, kSame, Grid::Cell, FaceNaming::Signed, kFfmpeg,
     "measured with ffmpeg 5.1 v360 and direction maps (docs/peers.md, tests/cli/test_peers.cpp)"},
    {Convention::Filament, "Filament (cmgen)", "+Y", true, kSame, Grid::Cell, FaceNaming::Short, kFilament,
     "measured with cmgen 1.9.25 and direction maps (tests/cli/test_peers.cpp); --extract names px..nz"},
    {Convention::Three, "three.js", "+Y", true, kSame, Grid::Cell, FaceNaming::Short, kThree,
     "three.js src/textures/CubeTexture.js (flipEnvMap), shaders/ShaderChunk/common.glsl.js (equirectUv), "
     "CubeTextureLoader (px nx py ny pz nz)"},
    {Convention::Unity, "Unity", "+Y", false, {{-1, 2, 3}}, Grid::Cell, FaceNaming::Signed, kUnity,
     "UnityGLTF SchemaExtensions.cs (CoordinateSpaceConversionScale -1, 1, 1); Unity built-in shaders "
     "Skybox-Panoramic.shader (ToRadialCoords), Skybox-Cubed.shader (texCUBE)"},
    {Convention::Unreal, "Unreal Engine", "+Z", false, {{1, 3, 2}}, Grid::Cell, FaceNaming::Signed, kUnreal,
     "Epic's GLTFExporter FGLTFCoreUtilities::ConvertVector (X, Z, Y); the cube's faces by the GPU's table in "
     "Unreal's world, not checked against Epic's source"},
    {Convention::Blender, "Blender", "+Z", true, {{1, -3, 2}}, Grid::Cell, FaceNaming::Signed, kBlender,
     "glTF-Blender-IO (X, Y, Z -> X, -Z, Y); Cycles kernel/camera/projection.h "
     "(direction_to_equirectangular, direction_to_mirrorball)"},
    {Convention::Pbrt, "pbrt-v4", "+Z", false, {{-3, 1, 2}}, Grid::Cell, FaceNaming::Signed, kPbrt,
     "pbrt-v4 util/math.h (EqualAreaSquareToSphere), lights.cpp (ImageInfiniteLight), imgtool makeequiarea"},
};

static_assert(std::size(kConventions) == std::size_t(Convention::Pbrt) + 1, "one row per convention, in the order of the enum");

}  // namespace

Mat3d Axes::matrix() const {
    Mat3d m(0.0);
    for (int r = 0; r < 3; ++r) {
        const int a = axis[std::size_t(r)];
        m[std::abs(a) - 1][r] = a < 0 ? -1.0 : 1.0;  // glm: m[column][row]
    }
    return m;
}

std::string Axes::text() const {
    std::string s = "(";
    for (int r = 0; r < 3; ++r) {
        const int a = axis[std::size_t(r)];
        if (r > 0) s += ", ";
        if (a < 0) s += '-';
        s += "xyz"[std::abs(a) - 1];
    }
    return s + ")";
}

std::span<const ConventionFacts> conventions() { return kConventions; }

const ConventionFacts& conventionFacts(Convention c) {
    for (const ConventionFacts& f : kConventions)
        if (f.id == c) return f;
    throw Error(Error::Kind::Internal, "convention " + std::to_string(int(c)) + " has no row in kConventions");
}

const ConventionFormat* conventionFormat(Convention c, Format f) {
    for (const ConventionFormat& r : conventionFacts(c).formats)
        if (r.format == f) return &r;
    return nullptr;
}

const ConventionFormat& requireConventionFormat(Convention c, Format f) {
    if (const ConventionFormat* r = conventionFormat(c, f)) return *r;
    std::string has;
    for (const ConventionFormat& r : conventionFacts(c).formats) {
        if (!has.empty()) has += ", ";
        has += std::string(toString(r.format));
    }
    throw Error(Error::Kind::Usage, "convention " + std::string(modeName(c)) + " defines no " +
                                        std::string(toString(f)) + " maps (it has: " + has + ")");
}

Mat3d conventionRotation(Convention from, Format fromFormat, Convention to, Format toFormat, const Mat3d& rotation) {
    const Mat3d in = requireConventionFormat(from, fromFormat).texel.matrix();
    const Mat3d out = requireConventionFormat(to, toFormat).texel.matrix();
    return glm::transpose(out) * rotation * in;
}

}  // namespace envmap
