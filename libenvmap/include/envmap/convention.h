// Conventions: how another engine or tool reads the texels of an environment map.
//
// libenvmap's own frame (mapping/*.h, docs/conventions.md) is glTF's: right-handed, +Y up,
// the front of a lat-long +Z. Other readers differ in their world axes (Unreal: Z up and
// left-handed; Blender: Z up), in how their cube faces are sampled (three.js flips x, the
// faces ffmpeg's v360 writes are mirrored), in where a lat-long's centre looks, and in the
// texel grid, layout and face names of their files. Each convention is one row of
// `kConventions` below: a signed permutation of the axes per format it defines (what the
// reader sees at a texel, in our frame) and its file defaults. Everything else composes
// from that row: a conversion from convention A to convention B is the rotation
// `conventionRotation` gives (the `--matrix` machinery: out(d) = in(R^T d)), exact texel
// permutations where the formats and grids match; the layout, grid and face names of an
// output come from `outputTarget` (io.h), which reads the row.
//
// Every row cites its source (a measurement with the installed tool, or the tool's source or
// documentation); docs/conventions.md has the table with the derivations.
#pragma once

#include "envmap/envmap.h"
#include "envmap/export.h"
#include "envmap/modes.h"

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace envmap {

// enum class Convention and its names are in envmap.h (an EnvMap records its convention).


// A signed permutation of the axes, the only kind of matrix a convention needs: component i
// of the image of p is the sign of axis[i] times p's component |axis[i]| - 1 (so {3, 2, -1}
// is (z, y, -x)). Products and transposes of these are exact in floating point, which keeps a
// conversion between two conventions of one format a texel permutation.
struct Axes {
    std::array<std::int8_t, 3> axis{1, 2, 3};

    ENVMAP_API Mat3d matrix() const;
    ENVMAP_API std::string text() const;  // "(z, y, -x)"
};

// What a convention says about one format.
struct ConventionFormat {
    Format format;
    // The direction, in libenvmap's frame, that the convention's reader sees at the texel
    // whose direction in mapping/<format>.h is p: `texel(p)`.
    Axes texel;
    // The layout its files have (Layout::Auto: the file type's default, outputTarget's rule).
    Layout layout = Layout::Auto;
};

struct ConventionFacts {
    Convention id;
    std::string_view title;    // "three.js"
    std::string_view up;       // its world's up axis, "+Y"
    bool rightHanded;
    // Its world coordinates of our direction p (our frame is glTF's, so this is its glTF
    // importer's or exporter's axis conversion where it has one).
    Axes world;
    std::optional<Grid> grid;  // the texel grid of its files; none: outputTarget's rule by file type
    FaceNaming faceNaming;     // the names of its one-file-per-face sets
    std::span<const ConventionFormat> formats;  // the formats it defines, each once
    std::string_view source;   // where the facts come from
};

// Every convention, in the order of the enum.
ENVMAP_API std::span<const ConventionFacts> conventions();
ENVMAP_API const ConventionFacts& conventionFacts(Convention c);
// The convention's row for a format, or nullptr when it defines no maps of that format.
ENVMAP_API const ConventionFormat* conventionFormat(Convention c, Format f);
// conventionFormat, or Error(Usage) "convention unreal defines no latlong maps (it has: cube)".
ENVMAP_API const ConventionFormat& requireConventionFormat(Convention c, Format f);

// The rotation a conversion applies (ConvertOptions::rotation's meaning, out(d) = in(R^T d),
// on the files' texel directions) to turn a map of `fromFormat` stored in convention `from`
// into one of `toFormat` stored in convention `to`, with the environment turned by `rotation`
// in libenvmap's frame between: T_to^T * rotation * T_from, T the conventions' texel axes.
// Error(Usage) when a convention does not define its format.
ENVMAP_API Mat3d conventionRotation(Convention from, Format fromFormat, Convention to, Format toFormat,
                                    const Mat3d& rotation = Mat3d(1.0));

}  // namespace envmap
