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

#include "envmap/image.h"
#include "envmap/mapping/common.h"

#include <optional>
#include <string>
#include <string_view>

namespace envmap {

enum class Format : std::uint8_t { Cube, LatLong, Sphere, Paraboloid };

// How the faces of a map sit in one or more files.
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
};

std::string_view toString(Format f);
std::string_view toString(Layout l);
std::optional<Format> parseFormat(std::string_view s);  // cube, latlong (equirect), sphere (mirrorball), paraboloid (dualparaboloid)
std::optional<Layout> parseLayout(std::string_view s);  // auto, single, sidebyside, separate (faces), hcross, vcross, hstrip, vstrip, exr

constexpr int faceCount(Format f) { return f == Format::Cube ? 6 : f == Format::Paraboloid ? 2 : 1; }
struct FaceDims { int width, height; };
// Face dimensions for a --size value; throws Error(Usage) if the size is invalid for the
// format (non-positive, odd lat-long width, or too large).
FaceDims faceDims(Format f, int size);
// Layouts valid for a format, and the default one for a file extension (".exr", ".hdr", ...).
bool layoutValidFor(Format f, Layout l);
Layout defaultLayout(Format f, std::string_view extension);

class EnvMap {
public:
    EnvMap() = default;
    // Allocates a map of the given format and --size (see faceDims), zero-filled.
    EnvMap(Format format, int size, int channels, Grid grid = Grid::Cell);

    Format format() const { return format_; }
    Grid grid() const { return grid_; }
    void setGrid(Grid g) { grid_ = g; }
    Layout layout() const { return layout_; }  // the layout it was read with, or Auto
    void setLayout(Layout l) { layout_ = l; }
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
    int size_ = 0;
    Image storage_;
};

// Generic mapping dispatch (the per-format headers hold the math).
FaceUV<double> directionToFace(Format f, const Vec3d& d);
Vec3d faceToDirection(Format f, int face, double u, double v);
bool uvInDomain(Format f, double u, double v);

}  // namespace envmap
