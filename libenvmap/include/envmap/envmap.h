// EnvMap: an environment map in memory — its format, grid, preferred file layout and the
// pixels of its faces as views over one allocation.
//
//   format       faces                         face size (for --size N)
//   Cube         6: +X -X +Y -Y +Z -Z          N x N    (OpenGL orientation, mapping/cube.h)
//   LatLong      1                             N x N/2  (mapping/latlong.h)
//   Sphere       1                             N x N    (mapping/sphere.h)
//   Paraboloid   2: front (+Z), back (-Z)      N x N    (mapping/paraboloid.h)
//
// Faces are stacked top to bottom in `storage` (a cube is a 1x6 vertical strip in memory,
// in GL orientation). How faces are arranged in a file (crosses, strips, OpenEXR's cube,
// separate files) is a Layout, packed and unpacked by layout.h — never resampled.
#pragma once

#include "envmap/export.h"
#include "envmap/formats.h"
#include "envmap/image.h"
#include "envmap/mapping/common.h"
#include "envmap/modes.h"

#include <optional>
#include <string>
#include <string_view>

namespace envmap {

inline constexpr ModeName<Grid> kGridNames[] = {
    {"cell", Grid::Cell}, {"node", Grid::Node}, {"gl", Grid::Cell}, {"exr", Grid::Node}};
constexpr std::span<const ModeName<Grid>> modeNames(Grid) { return kGridNames; }
constexpr std::string_view modeKind(Grid) { return "texel grid"; }

inline constexpr ModeName<Layout> kLayoutNames[] = {
    {"auto", Layout::Auto},       {"single", Layout::Single}, {"sidebyside", Layout::SideBySide},
    {"separate", Layout::Separate}, {"hcross", Layout::HCross}, {"vcross", Layout::VCross},
    {"hstrip", Layout::HStrip},   {"vstrip", Layout::VStrip}, {"exr", Layout::ExrCube},
    {"eac3x2", Layout::Eac3x2},   {"faces", Layout::Separate},  {"exrcube", Layout::ExrCube}};
constexpr std::span<const ModeName<Layout>> modeNames(Layout) { return kLayoutNames; }
constexpr std::string_view modeKind(Layout) { return "layout"; }

inline constexpr ModeName<FaceNaming> kFaceNamingNames[] = {
    {"signed", FaceNaming::Signed}, {"short", FaceNaming::Short}, {"long", FaceNaming::Long}, {"words", FaceNaming::Words}};
constexpr std::span<const ModeName<FaceNaming>> modeNames(FaceNaming) { return kFaceNamingNames; }
constexpr std::string_view modeKind(FaceNaming) { return "face naming"; }

// The convention a map's texels are stored in (convention.h has each one's facts).
enum class Convention : std::uint8_t {
    OpenGl,     // OpenGL 4.5 (today's default: mapping/*.h as they are)
    OpenGlKtx,  // Khronos KTX 2.0 / Vulkan: the same cube face table and first row t = 0
    Direct3d,   // Direct3D: left-handed, z negated against a right-handed scene
    OpenExr,    // OpenEXR's ImfEnvmap (exrenvmap): node grid, its cube layout
    Ffmpeg,     // ffmpeg's v360 filter (measured)
    Filament,   // Filament and its cmgen (measured)
    Three,      // three.js
    Unity,      // Unity: left-handed, +Y up
    Unreal,     // Unreal Engine: left-handed, +Z up
    Blender,    // Blender (Cycles, EEVEE): right-handed, +Z up
    Pbrt,       // pbrt-v4: its infinite lights' frame
};
inline constexpr ModeName<Convention> kConventionNames[] = {
    {"opengl", Convention::OpenGl},     {"opengl-ktx", Convention::OpenGlKtx}, {"direct3d", Convention::Direct3d},
    {"openexr", Convention::OpenExr},   {"ffmpeg", Convention::Ffmpeg},        {"filament", Convention::Filament},
    {"three", Convention::Three},       {"unity", Convention::Unity},          {"unreal", Convention::Unreal},
    {"blender", Convention::Blender},   {"pbrt", Convention::Pbrt},            {"gl", Convention::OpenGl},
    {"vulkan", Convention::OpenGlKtx},  {"ktx", Convention::OpenGlKtx},        {"ktx2", Convention::OpenGlKtx},
    {"d3d", Convention::Direct3d},      {"exr", Convention::OpenExr},          {"exrenvmap", Convention::OpenExr},
    {"v360", Convention::Ffmpeg},       {"cmgen", Convention::Filament},       {"threejs", Convention::Three},
    {"ue", Convention::Unreal},         {"cycles", Convention::Blender},       {"pbrt-v4", Convention::Pbrt}};
constexpr std::span<const ModeName<Convention>> modeNames(Convention) { return kConventionNames; }
constexpr std::string_view modeKind(Convention) { return "convention"; }

ENVMAP_API std::string_view toString(Format f);
ENVMAP_API std::string_view toString(Layout l);
ENVMAP_API std::optional<Format> parseFormat(std::string_view s);  // cube, latlong (equirect), sphere (mirrorball), paraboloid (dualparaboloid)
ENVMAP_API std::optional<Layout> parseLayout(std::string_view s);  // auto, single, sidebyside, separate (faces), hcross, vcross, hstrip, vstrip, exr

// Face dimensions for a --size value; throws Error(Usage) if the size is invalid for the
// format (non-positive, odd lat-long width, or too large).
ENVMAP_API FaceDims faceDims(Format f, int size);
// Throws Error(Usage) unless a map of `format` at `size` with `channels` can be made (what the
// EnvMap constructor checks before it allocates).
ENVMAP_API void checkMapSize(Format format, int size, int channels);
// Layouts valid for a format, and the default one for a file extension (".exr", ".hdr", ...).
ENVMAP_API bool layoutValidFor(Format f, Layout l);
ENVMAP_API Layout defaultLayout(Format f, std::string_view extension);

class ENVMAP_API EnvMap {
public:
    EnvMap() = default;
    // Allocates a map of the given format and --size (see faceDims), zero-filled.
    EnvMap(Format format, int size, int channels, Grid grid = Grid::Cell);

    Format format() const { return format_; }
    Grid grid() const { return grid_; }
    void setGrid(Grid g) { grid_ = g; }
    Layout layout() const { return layout_; }  // the layout it was read with, or Auto
    void setLayout(Layout l) { layout_ = l; }
    // The convention its texels are stored in (convention.h): what reader they are meant for.
    Convention convention() const { return convention_; }
    void setConvention(Convention c) { convention_ = c; }
    int size() const { return size_; }
    int channels() const { return storage_.channels(); }
    int faceCount() const { return envmap::faceCount(format_); }
    int faceWidth() const { return storage_.width(); }
    int faceHeight() const { return faceCount() ? storage_.height() / faceCount() : 0; }
    std::size_t texelCount() const { return storage_.pixelCount(); }
    bool empty() const { return storage_.empty(); }

    ImageView face(int i) { return storage_.view().sub(0, i * faceHeight(), faceWidth(), faceHeight()); }
    ConstImageView face(int i) const { return storage_.view().sub(0, i * faceHeight(), faceWidth(), faceHeight()); }
    Image& storage() { return storage_; }
    const Image& storage() const { return storage_; }

    // Which texels hold data: inside the disk for sphere and paraboloid maps, all otherwise.
    bool texelInDomain(int face, int x, int y) const;

private:
    Format format_ = Format::Cube;
    Grid grid_ = Grid::Cell;
    Layout layout_ = Layout::Auto;
    Convention convention_ = Convention::OpenGl;
    int size_ = 0;
    Image storage_;
};

// Generic mapping dispatch (the per-format headers hold the math).
ENVMAP_API FaceUV<double> directionToFace(Format f, const Vec3d& d);
ENVMAP_API Vec3d faceToDirection(Format f, int face, double u, double v);
ENVMAP_API bool uvInDomain(Format f, double u, double v);

}  // namespace envmap
