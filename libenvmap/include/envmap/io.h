// File access. Reads and writes OpenEXR files through OpenEXR, and every other format
// OpenImageIO handles (HDR, PNG, JPEG, TIFF, ...) through the OpenImageIO module
// libenvmap_oiio.so, loaded on first use. 8-bit and 16-bit integer files are decoded to
// scene-linear through OpenColorIO (config in data/ocio/) and encoded back on write; float
// files are taken as linear.
// Outputs are written atomically: a temporary file in the same folder, then rename(2), so a
// failed or killed run never leaves a half-written file or destroys an existing one.
//
// Files written by libenvmap carry string attributes envmap:format, envmap:layout and
// envmap:grid (and envmap:convention for a map in a convention other than opengl), and EXR files OpenEXR's standard `envmap` attribute (latlong / cube), so that
// every file reads back unambiguously. No OpenImageIO type appears in this header.
#pragma once

#include "envmap/envmap.h"
#include "envmap/export.h"
#include "envmap/layout.h"
#include "envmap/modes.h"

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace envmap {

// How readEnvMap decided a property of a map (its format, layout or grid): a ReadOptions
// field (the CLI's --from, --in-layout, --in-grid), libenvmap's envmap:* tags, OpenEXR's
// envmap attribute, the '%' pattern of the path (the face names of the files found), the
// image's shape (a guess from the aspect ratio), the default, or a texture container's own
// structure (a KTX2 or DDS cube map: six faces on the cell grid).
enum class Decision : std::uint8_t { Option, Tag, EnvmapAttribute, FileName, AspectRatio, Default, Container };
inline constexpr ModeName<Decision> kDecisionNames[] = {
    {"option", Decision::Option},           {"tag", Decision::Tag},
    {"envmap-attribute", Decision::EnvmapAttribute}, {"file-name", Decision::FileName},
    {"aspect-ratio", Decision::AspectRatio}, {"default", Decision::Default}, {"container", Decision::Container}};
constexpr std::span<const ModeName<Decision>> modeNames(Decision) { return kDecisionNames; }
constexpr std::string_view modeKind(Decision) { return "decision"; }

struct Decided {
    Decision format = Decision::Default;
    Decision layout = Decision::Default;
    Decision grid = Decision::Default;
    Decision convention = Decision::Default;  // Default: opengl
};

struct FileInfo {
    std::string path;
    std::string fileFormat;   // OpenImageIO's format name: "openexr", "hdr", "png", ...
    int width = 0, height = 0, channels = 0;
    std::string pixelType;    // "half", "float", "uint8", ...
    std::string colorspace;   // colour space the pixels were decoded from
    std::string exrEnvmap;    // OpenEXR envmap attribute: "latlong", "cube" or ""
    std::optional<Format> taggedFormat;  // from envmap:format / the EXR attribute
    std::optional<Layout> taggedLayout;
    std::optional<Grid> taggedGrid;
    std::optional<Convention> taggedConvention;  // from envmap:convention
    // What the reader did that the file does not say by itself, one sentence each naming the
    // file: the part of a multi-part OpenEXR file read and those left out, a data window other
    // than the display window, channels filled in or left out (docs/stability.md, "Inputs").
    std::vector<std::string> warnings;
    // readFileInfo, readImage: where the tagged values come from (Tag or EnvmapAttribute;
    // Default for one that is unset). readEnvMap: how the map's format, layout and grid were
    // decided.
    Decided decided;
    // readEnvMap of a '%' pattern: the naming of the face files found.
    std::optional<FaceNaming> faceNaming;
};

struct ReadOptions {
    std::optional<Format> format;  // force the format (needed for 2:1 paraboloids without tags)
    Layout layout = Layout::Auto;  // force the layout
    std::optional<Grid> grid;      // force the texel grid
    // The convention the file's texels are stored in (convention.h); unset: its
    // envmap:convention tag, else opengl. Error(Usage) when it defines no map of the format.
    std::optional<Convention> convention;
    std::string colorspace;        // decode from this colour space ("" = from the file / its type)
    int threads = 0;               // OpenEXR decoding threads (0 = all cores)
    // The part of a multi-part OpenEXR file to read: its index or its name; "" takes the first
    // part with an envmap attribute, else the first with R, G, B or Y channels, else part 0.
    std::string part;
};

// OpenEXR's compression methods (OpenEXR's Imf::Compression; B44, B44A, DWAA, DWAB and
// PXR24 are lossy for half or float data, the others lossless).
enum class ExrCompression : std::uint8_t { None, Rle, Zips, Zip, Piz, Pxr24, B44, B44a, Dwaa, Dwab };
inline constexpr ModeName<ExrCompression> kExrCompressionNames[] = {
    {"none", ExrCompression::None}, {"rle", ExrCompression::Rle},     {"zips", ExrCompression::Zips},
    {"zip", ExrCompression::Zip},   {"piz", ExrCompression::Piz},     {"pxr24", ExrCompression::Pxr24},
    {"b44", ExrCompression::B44},   {"b44a", ExrCompression::B44a},   {"dwaa", ExrCompression::Dwaa},
    {"dwab", ExrCompression::Dwab}};
constexpr std::span<const ModeName<ExrCompression>> modeNames(ExrCompression) { return kExrCompressionNames; }
constexpr std::string_view modeKind(ExrCompression) { return "EXR compression"; }

// The packed unsigned-float texel formats of KTX2 and DDS outputs (WriteOptions::packed): three
// channels in 32 bits, no alpha, nothing below 0. B10G11R11 keeps 6 (R, G) and 5 (B) mantissa
// bits with its own exponent each, up to 65024 (B: 64512); E5B9G9R9 keeps 9 bits each under one
// shared exponent, up to 65408 (its error is relative to the texel's brightest channel).
enum class PackedFloat : std::uint8_t { None, B10G11R11, E5B9G9R9 };
inline constexpr ModeName<PackedFloat> kPackedFloatNames[] = {
    {"b10g11r11", PackedFloat::B10G11R11}, {"r11g11b10", PackedFloat::B10G11R11},
    {"e5b9g9r9", PackedFloat::E5B9G9R9},   {"rgb9e5", PackedFloat::E5B9G9R9}, {"r9g9b9e5", PackedFloat::E5B9G9R9}};
constexpr std::span<const ModeName<PackedFloat>> modeNames(PackedFloat) { return kPackedFloatNames; }
constexpr std::string_view modeKind(PackedFloat) { return "packed texel format"; }

struct WriteOptions {
    Layout layout = Layout::Auto;  // Auto: defaultLayout(format, extension); .ktx2 stores faces, no layout
    bool half = false;             // EXR: 16-bit half floats (values clamped to +-65504)
    std::string colorspace;        // encode to this colour space ("" = sRGB for 8/16-bit files)
    int threads = 0;               // OpenEXR encoding threads (0 = all cores)
    ExrCompression compression = ExrCompression::Zip;  // EXR outputs
    // The method's level, where it has one; < 0: OpenEXR's default. ZIP, ZIPS: zlib's level
    // 0-9 (OpenEXR's default 4); DWAA, DWAB: the quantisation level, > 0 (default 45, larger
    // is smaller and lossier). Error(Usage) from a write for other methods or levels.
    double compressionLevel = -1;
    // KTX2 and DDS outputs: the full mip chain (face size a power of two), each level's texel
    // the mean of its 2 x 2 children weighted by their exact solid angles; else level 0 alone.
    // OpenEXR outputs (one file, a single-image layout, the cell grid): a tiled file of OpenEXR's
    // MIPMAP_LEVELS, ROUND_DOWN, its levels by the same rule while the map's faces halve and
    // the map's mean over the sphere below that (io/map_mips.cpp). KTX2
    // stores half (VK_FORMAT_R16G16B16A16_SFLOAT) unless `half` is false and the caller asked
    // for float (R32G32B32A32_SFLOAT).
    bool mips = false;
    // KTX2 and DDS outputs: a packed format instead of RGBA half or float (`half` is then
    // ignored): VK_FORMAT_B10G11R11_UFLOAT_PACK32 / DXGI_FORMAT_R11G11B10_FLOAT or
    // VK_FORMAT_E5B9G9R9_UFLOAT_PACK32 / DXGI_FORMAT_R9G9B9E5_SHAREDEXP. Error(Usage) for other files.
    PackedFloat packed = PackedFloat::None;
    // Layout::Separate: the names that replace the '%' (paraboloids keep front and back).
    FaceNaming faceNaming = FaceNaming::Signed;
};

// Why `level` does not fit `compression` (WriteOptions::compressionLevel), or "" when it does.
ENVMAP_API std::string exrCompressionLevelProblem(ExrCompression compression, double level);

struct WriteReport {
    std::vector<std::string> files;   // files written
    std::int64_t clampedHalf = 0;     // texel channels beyond +-65504 clamped by a --half write
    std::int64_t clampedLdr = 0;      // texel channels outside [0,1] clipped by an 8-bit encode
    // Radiance RGBE (.hdr) holds neither negative values nor values from 2^127 up: negatives
    // are written as 0, values beyond as the largest code (about 1.7e38), and counted.
    std::int64_t negativeZeroed = 0;  // .hdr, packed floats: negative texel channels written as 0
    std::int64_t clampedRgbe = 0;     // .hdr: texel channels beyond the RGBE range clamped to it
    std::int64_t nonFiniteZeroed = 0; // NaN/Inf channels a .hdr, 8-bit or E5B9G9R9 file cannot store
    bool alphaDropped = false;        // the file format holds no alpha (JPEG, HDR, packed floats): it was left out
    // Packed KTX2/DDS outputs (WriteOptions::packed): channels beyond the format's largest
    // finite value written as it (negatives and NaN are counted in negativeZeroed and
    // nonFiniteZeroed), and the largest rounding error of the map's own level, relative to
    // its texel's brightest channel (texels of at least 2^-14).
    std::int64_t clampedPacked = 0;
    double packedMaxRelError = 0;
    // A mip-mapped OpenEXR output (WriteOptions::mips): the levels written, level 0 included.
    int mipLevels = 0;
    // Hidden temporaries of earlier writes of the same files that were killed mid-write
    // (".NAME.tmpPID-N.ext" whose process is gone and that nothing touched for 10 minutes),
    // removed after this write was published.
    std::vector<std::string> staleTempsRemoved;
    // Outputs that replaced a file with other hard links: those names keep the earlier contents
    // (a write replaces the file by rename(2), it never rewrites it in place).
    std::vector<std::string> hardLinksDetached;
};

// Reads an image file as linear float. Throws Error(Input) naming the file and the problem.
ENVMAP_API Image readImage(const std::string& path, const std::string& colorspace = "", FileInfo* info = nullptr);
// Reads just the header (no pixels).
ENVMAP_API FileInfo readFileInfo(const std::string& path);

// Reads an environment map. A path containing '%' reads Layout::Separate files, unless a file
// of that very name exists (and options.layout is not Separate): then that file. The faces
// are looked for under every FaceNaming (the one whose first face file exists; Error(Input)
// when files of two namings exist). The layout comes from (in order) options, the file's
// tags, the OpenEXR envmap attribute, the aspect ratio; an ambiguous or impossible shape is
// Error(Input) saying what was expected. `info->decided` says which of these decided.
ENVMAP_API EnvMap readEnvMap(const std::string& path, const ReadOptions& options = {}, FileInfo* info = nullptr);

// How a map of `format` is stored at `path`: the one rule the CLI and library callers share.
//   layout  `layout`, or for Auto: separate files when the path has a '%', else the format's
//           default for the extension (OpenEXR's cube for a cube in .exr, hcross for other
//           cube files, side by side for paraboloids, one image otherwise); when a grid is
//           given that the default layout cannot hold (a cell-grid cube in .exr), the
//           format's default for other files.
//   grid    `grid`, or unset: node for OpenEXR envmaps (the exr cube layout, or a lat-long
//           in .exr, as ImfEnvmap samples them) and cell otherwise.
//   convention  the convention the map is stored in (convention.h) sets what it defines: its
//           layout for the format (ffmpeg's cube strip, OpenEXR's cube) where `layout` is Auto
//           and the path names one image, its grid where `grid` is unset, and its face naming.
// Throws Error(Usage) when the layout does not suit the format or the grid the layout, or the
// convention defines no map of the format.
struct OutputTarget {
    Layout layout = Layout::Auto;  // never Auto in a result
    Grid grid = Grid::Cell;
    FaceNaming faceNaming = FaceNaming::Signed;  // for Layout::Separate (WriteOptions::faceNaming)
};
ENVMAP_API OutputTarget outputTarget(Format format, const std::string& path, Layout layout = Layout::Auto,
                          std::optional<Grid> grid = std::nullopt, Convention convention = Convention::OpenGl);

// Writes an environment map atomically. Layout::Auto is outputTarget's layout for the map's
// format and grid; Layout::Separate needs a '%' in the path.
ENVMAP_API WriteReport writeEnvMap(const EnvMap& map, const std::string& path, const WriteOptions& options = {});

// The mip chain of a cell-grid cube map: level 0 is `cube`, each texel of level l + 1 the mean
// of its 2 x 2 children at level l weighted by their exact solid angles, so that every level
// keeps the map's integral over each of its texels (a constant map stays constant). `levels`
// 0: while the face size is even (a power of two: down to 1 x 1). Error(Usage) for other maps
// or more levels than the face size halves to. What KTX2 and DDS outputs write with `mips`.
ENVMAP_API std::vector<EnvMap> cubeMipPyramid(const EnvMap& cube, int levels = 0);

// Writes a cube map whose mip levels are given, level by level (`levels[l]` a cell-grid cube
// with faces of levels[0]'s size >> l: the prefiltered chains of ibl.h), atomically, with
// `options.half` (and for OpenEXR the compression) as for writeEnvMap:
//   .ktx2, .dds  the levels as the containers store a mip chain;
//   .exr         one tiled part with OpenEXR's MIPMAP_LEVELS and ROUND_DOWN, each level the
//                faces stacked top to bottom as the map stores them (the vstrip layout, cell
//                grid, tagged envmap:format, envmap:layout, envmap:grid and envmap:levels, the
//                number of levels given, and envmap:convention for levels in another
//                convention than libenvmap's); OpenEXR's chain of an N x 6N image goes on to 1 x 1,
//                and its levels past the given ones are each the 2 x 2 box mean of the level
//                above (1 x 3 and 1 x 1 hold no cube). The face size must be a power of two.
// Error(Usage) for other extensions or levels that do not form a chain.
// Reads back what writeCubeMipChain writes to OpenEXR: the envmap:levels levels of a tiled
// MIPMAP_LEVELS file tagged envmap:format cube, each unpacked by its envmap:layout and
// envmap:grid tags, in the convention of its envmap:convention tag (libenvmap's without one).
// Without envmap:levels, every level whose faces the layout can hold. A KTX2 or DDS cube map
// (by its magic number) gives its mip levels, RGB, in libenvmap's convention (what those
// containers store). Error(Input) for other files.
ENVMAP_API std::vector<EnvMap> readCubeMipChain(const std::string& path, int threads = 0);

ENVMAP_API WriteReport writeCubeMipChain(std::span<const EnvMap> levels, const std::string& path,
                                         const WriteOptions& options = {});

// Throws the Error a write of `path` with `options` would, for what is known before the pixels:
// no image writer for the extension, a folder that does not exist or that this process cannot
// write into, a folder at `path`, an unknown colour space or compression level. A path with a
// '%' (one file per face) is checked for one face: the folder and the extension of the set.
ENVMAP_API void checkOutput(const std::string& path, const WriteOptions& options = {});

// Removes the temporaries of the writes in progress in this process (the hidden files that
// become outputs by rename(2)). Async-signal-safe (it only calls unlink(2)): for a handler of
// SIGINT, SIGTERM or SIGHUP that then ends the process; the library installs none itself.
ENVMAP_API void removeTemporaries() noexcept;

// Writes one image atomically, with optional string attributes (name, value).
ENVMAP_API WriteReport writeImage(const Image& image, const std::string& path, const WriteOptions& options = {},
                       const std::vector<std::pair<std::string, std::string>>& attributes = {});

// The OpenColorIO config in use ("" when OCIO is not built in), and the colour spaces it offers.
ENVMAP_API std::string ocioConfigPath();
ENVMAP_API std::vector<std::string> colorspaces();

}  // namespace envmap
