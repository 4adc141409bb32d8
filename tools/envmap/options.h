// Option groups shared by several subcommands (reading maps, rotation, threads).
#pragma once

#include "cli.h"

#include <envmap/convert.h>
#include <envmap/io.h>
#include <envmap/preview.h>

namespace envmap::cli {

// --from, --in-layout, --in-grid, --in-colorspace, --part
std::vector<OptionSpec> readOptionSpecs();
// --in-convention (for the commands whose result depends on how the input's texels are
// oriented: convert, info, preview)
OptionSpec inConventionOptionSpec();
ReadOptions readOptionsFrom(const Args& a);
// readEnvMap, its FileInfo warnings (channels filled in or left out, the part read, the data
// window) passed to warn(): on stderr unless `quiet`, and in --json's "warnings".
EnvMap readInput(const std::string& path, const ReadOptions& options, bool quiet, FileInfo* info = nullptr);

// How readEnvMap decided the input's format, layout and grid (FileInfo::decided, with `read`
// the options it was given): {"format": "aspect-ratio", "layout": ..., "grid": ...,
// "face_naming": "signed" or null} for --json, and one line for text ("format by aspect ratio
// (2:1), layout by aspect ratio, grid default (cell)").
nlohmann::json decidedJson(const FileInfo& info);
std::string decidedText(const FileInfo& info, const EnvMap& map, const ReadOptions& read);
// The warning for a format guessed from the aspect ratio (no option, tag or attribute), naming
// --from and --in-layout; nothing otherwise.
void warnIfGuessed(const std::string& path, const FileInfo& info, const EnvMap& map, bool quiet);

// --exposure EV and --tone CURVE for outputs that clip to [0, 1] (8-bit and 16-bit integer
// files: PNG, JPEG...), as preview applies them; usage errors on HDR outputs, which store the
// values as they are. The same in convert and bake.
struct ToneOptions {
    double exposure = 0.0;
    ToneCurve tone = ToneCurve::Clamp;
    bool active() const { return exposure != 0.0 || tone != ToneCurve::Clamp; }
};
std::vector<OptionSpec> toneOptionSpecs();
ToneOptions toneOptionsFrom(const Args& a, const std::string& out);
// The hint for an 8-bit write that clipped HDR values.
inline constexpr const char* kClipHint = "--exposure or --tone reinhard|aces keeps them";

// --rotate yaw,pitch,roll (degrees) or --matrix m00,m01,...,m22 (row-major)
std::vector<OptionSpec> rotationOptionSpecs();
Mat3d rotationFrom(const Args& a);

// --layout, --grid, --half, --colorspace, --convention of an output map of format `to` written to `path`:
// the layout defaults from the extension; the grid "auto" is node for OpenEXR envmaps (the
// exr cube layout, or a lat-long written to .exr) and cell otherwise.
struct OutputTarget {
    WriteOptions write;
    Grid grid = Grid::Cell;
    Convention convention = Convention::OpenGl;  // --convention
    bool pixelTypeGiven = false;  // --pixel-type or --half; else a command may follow its input
};
std::vector<OptionSpec> outputOptionSpecs();
OutputTarget outputTargetFrom(const Args& a, Format to, const std::string& path);

// The memory a request may take (README "Memory", docs/stability.md "Memory"): --max-memory
// where the command has it, else $ENVMAP_MAX_MEMORY, else 3/4 of the physical memory (or of
// the cgroup's memory.max when lower); never more than the address space left under
// RLIMIT_AS (ulimit -v). A SIZE is bytes with an optional k, M, G or T (decimal; Ki, Mi, Gi,
// Ti binary) and B, or a percentage of the physical memory ("50%").
struct MemoryBudget {
    double bytes = 0;
    std::string source;  // "--max-memory 8G", "3/4 of this machine's memory", ...
};
OptionSpec memoryOptionSpec();
MemoryBudget memoryBudget(const Args& a);
// Throws Error(Usage) before anything is allocated when the estimate `needed` (bytes, the sum
// of `parts`: "the output 10.4 GB", ...) exceeds the budget, naming `request` and both sizes.
void checkMemory(const Args& a, const std::string& request, const std::vector<std::pair<std::string, double>>& parts);
// The float bytes of `texels` x `channels`, and the peak of writing them to `path` in `layout`
// beyond the map itself: the packed layout image (cross layouts hold 12 face areas for 6
// faces) times the encoder's share, measured: OpenEXR 1, other float files 1.3, 8-bit files
// 6.5 (OpenImageIO's conversions and the read-back check of writers without an I/O proxy).
double floatBytes(double texels, int channels);
// Texels of a map of `format` at `size` (Error(Usage) for a size the format refuses).
double mapTexels(Format format, int size);
double writePeakBytes(double texels, int channels, Layout layout, const std::string& path);

Format parseFormatOrThrow(const std::string& s, const char* option);
Layout parseLayoutOrThrow(const std::string& s, const char* option);
Grid parseGridOrThrow(const std::string& s, const char* option);
Filter parseFilterOrThrow(const std::string& s);
// Whether `path` names a texture container (.ktx2, .dds): a cube map with its faces stored
// as faces, half or float, with or without a mip chain.
bool isTextureContainer(const std::string& path);
std::string extensionOf(const std::string& path);

}  // namespace envmap::cli
