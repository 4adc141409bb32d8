// Layouts: how the faces of an EnvMap are arranged in image files. Packing and unpacking
// only move texels (with the flips a layout's face orientation needs); they never resample.
//
//   HCross (4N x 3N)        VCross (3N x 4N)        HStrip (6N x N)      ExrCube (N x 6N)
//        +Y                      +Y                  +X -X +Y -Y +Z -Z    +X  OpenEXR CubeMap:
//     -X +Z +X -Z             -X +Z +X                                    -X  faces flipped
//        -Y                      -Y                 VStrip (N x 6N):      +Y  (±X, ±Z: left-right;
//                                -Z (rotated 180)    same order, down     -Y   ±Y: top-bottom)
//                                                                         +Z  relative to GL, and
//                                                                         -Z  Grid::Node texels
//   Eac3x2 ((3N + 4) x (2N + 8), equi-angular cubes: YouTube's frame as ffmpeg's v360 `eac`
//   writes it): +X +Z -X above -Y -Z +Y, two texels of padding (written as the nearest
//   face texel) left and right of the image and above and below each row of faces.
// Unused cells of a cross are written as zero. Paraboloid SideBySide is front | back.
#pragma once

#include "envmap/envmap.h"
#include "envmap/export.h"

#include <optional>
#include <string>
#include <vector>

namespace envmap {

// Packs a map into one image in a single-image layout (Single, SideBySide, crosses, strips,
// ExrCube). Throws Error(Usage) if the layout does not suit the format.
ENVMAP_API Image packLayout(const EnvMap& map, Layout layout);

// Unpacks one image holding a whole map. The image's shape must match the layout exactly;
// otherwise Error(Input) says which shape was expected. `grid` is the texel grid to record
// (ExrCube always implies Grid::Node).
ENVMAP_API EnvMap unpackLayout(ConstImageView image, Format format, Layout layout, Grid grid = Grid::Cell);

// The format and layout an image of this shape most likely holds, from its aspect ratio:
//   2:1 lat-long, 1:1 sphere, 4:3 HCross, 3:4 VCross, 6:1 HStrip, 1:6 VStrip.
// With `format` given, the layout that format would have at this shape (2:1 with
// paraboloid gives SideBySide). std::nullopt if no layout fits.
struct DetectedLayout {
    Format format;
    Layout layout;
};
ENVMAP_API std::optional<DetectedLayout> detectLayout(int width, int height, std::optional<Format> format = std::nullopt);

// A one-line description of the shapes accepted for a format, for error messages.
ENVMAP_API std::string expectedShapes(std::optional<Format> format);

// Face names used in Separate file names: for cubes "+X".."-Z" (FaceNaming::Signed), px..nz,
// posx..negz or right left top bottom front back; "front"/"back" for paraboloids (every naming).
ENVMAP_API std::vector<std::string> separateFaceNames(Format format, FaceNaming naming = FaceNaming::Signed);

}  // namespace envmap
