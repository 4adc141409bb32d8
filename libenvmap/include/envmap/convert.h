// CPU resampling between formats.
//
// Every output texel centre is mapped to its direction (output format's toDirection),
// rotated, and looked up in the source (source format's toFace) with the chosen filter:
//   Nearest   the texel containing the point.
//   Bilinear  continuous everywhere on the sphere: across cube edges (seamless, as
//             GL_TEXTURE_CUBE_MAP_SEAMLESS), across the lat-long seam and over the poles,
//             and at paraboloid/sphere rims (guard texels). Its cost per output texel does
//             not depend on the source size.
//   Bicubic   Catmull-Rom, through the same borders, clamped to the central texels' range.
//   Area      the solid-angle-weighted mean of the source over the output texel's
//             footprint on the sphere (src/convert/area.cpp).
// Output texels outside a disk domain are filled per ConvertOptions::outside.
#pragma once

#include "envmap/envmap.h"
#include "envmap/export.h"
#include "envmap/filter.h"

#include <functional>
#include <optional>
#include <string_view>

namespace envmap {

struct ConvertOptions {
    Format to = Format::Cube;
    int size = 0;                    // 0: matched to the source (defaultSize)
    Filter filter = Filter::Bilinear;
    Grid grid = Grid::Cell;          // texel grid of the output
    Mat3d rotation{1.0};             // out(d) = in(rotation^T d): rotates the environment by `rotation`
    // The convention the output is stored in (convention.h); the source's is src.convention().
    // The conversion applies conventionRotation(src's, this, rotation) instead of `rotation`.
    Convention convention = Convention::OpenGl;
    Outside outside = Outside::Extend;
    NanPolicy nan = NanPolicy::Repair;
    int threads = 0;                 // 0: all hardware threads; output is identical for any count
    std::function<bool(double)> progress;  // called with the fraction done; return false to cancel
};

struct ConvertStats {
    std::int64_t nonFiniteSource = -1;  // NaN/Inf values in the source; counted only under NanPolicy::Error (-1: not counted)
    double seconds = 0.0;
    bool copied = false;  // the output is the source's texels (same format, size, grid and texel axes, no rotation)
};

// The output --size that keeps the angular resolution at the centre of the source's faces:
// cube N  ~  lat-long 4N  ~  sphere 2N  ~  paraboloid 2N.
ENVMAP_API int defaultSize(Format from, int fromSize, Format to);

// Counts NaN/Inf values of an image (used by the CLI's report and NanPolicy::Error).
ENVMAP_API std::int64_t countNonFinite(const Image& image);

// A conversion to the source's own format, size, texel grid and texel axes (conventions whose
// rows for the format agree) without rotation copies the
// texels (any filter: each output texel is its source texel, bit for bit), applying the NaN
// policy; a disk format's texels outside the disk are filled per `outside`, as resampling
// fills them.
// Throws Error(Usage) for invalid sizes, a convention that defines no map of its format, Error(Numeric) under NanPolicy::Error,
// Error(Output) "cancelled" when progress returns false.
ENVMAP_API EnvMap convert(const EnvMap& src, const ConvertOptions& options, ConvertStats* stats = nullptr);

// The map with its texels stored in convention `to` (convention.h), at its own format, size and
// grid: the nearest filter, a texel permutation, wherever the two conventions' rows map the
// format's texel centres onto each other (every pair of rows but ffmpeg's octahedron against the
// others, at even sizes and lat-long widths divisible by 4), a bilinear resampling otherwise. What the library's consumers of a map (the preview, a bake's
// background) do before they sample it in libenvmap's frame (Convention::OpenGl).
ENVMAP_API EnvMap inConvention(const EnvMap& map, Convention to, int threads = 0);

// Rotation from yaw (about +Y), pitch (about +X) and roll (about +Z), in degrees, applied
// in that order: R = Ry(yaw) * Rx(pitch) * Rz(roll).
ENVMAP_API Mat3d rotationFromYawPitchRoll(double yawDeg, double pitchDeg, double rollDeg);

}  // namespace envmap
