// Option groups shared by several subcommands (reading maps, rotation, threads).
#pragma once

#include "cli.h"

#include <envmap/convert.h>
#include <envmap/io.h>

namespace envmap::cli {

// --from, --in-layout, --in-grid, --in-colorspace
std::vector<OptionSpec> readOptionSpecs();
ReadOptions readOptionsFrom(const Args& a);

// --rotate yaw,pitch,roll (degrees) or --matrix m00,m01,...,m22 (row-major)
std::vector<OptionSpec> rotationOptionSpecs();
Mat3d rotationFrom(const Args& a);

// --layout, --grid, --half, --colorspace of an output map of format `to` written to `path`:
// the layout defaults from the extension; the grid "auto" is node for OpenEXR envmaps (the
// exr cube layout, or a lat-long written to .exr) and cell otherwise.
struct OutputTarget {
    WriteOptions write;
    Grid grid = Grid::Cell;
    bool pixelTypeGiven = false;  // --pixel-type or --half; else a command may follow its input
};
std::vector<OptionSpec> outputOptionSpecs();
OutputTarget outputTargetFrom(const Args& a, Format to, const std::string& path);

Format parseFormatOrThrow(const std::string& s, const char* option);
Layout parseLayoutOrThrow(const std::string& s, const char* option);
Grid parseGridOrThrow(const std::string& s, const char* option);
Filter parseFilterOrThrow(const std::string& s);
std::string extensionOf(const std::string& path);

}  // namespace envmap::cli
