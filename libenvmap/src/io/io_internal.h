// Private pieces of the file layer shared by src/io/*.cpp (no OIIO/OCIO types here either).
#pragma once

#include "envmap/envmap.h"
#include "envmap/image.h"
#include "envmap/io.h"
#include "oiio/api.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <istream>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace envmap::io {

// The reference space of every in-memory map, and the default space of 8/16-bit files.
inline constexpr const char* kLinear = "lin_rec709";
inline constexpr const char* kSrgb = "srgb_texture";

// Canonical name of a colour space (aliases and case are accepted). Throws Error(Usage)
// listing the valid names when `name` is unknown; `what` says where the name came from.
std::string canonicalColorspace(const std::string& name, const std::string& what);
// Like canonicalColorspace, but returns "" for an unknown name instead of throwing.
std::string tryCanonicalColorspace(const std::string& name);

// Transforms pixels in place between colour spaces (canonical names). Colour is in the first
// three channels (1-2 channels: grey in channel 0); alpha (channel 2 of 2, 4 of 4) is untouched.
void transformColor(float* data, std::size_t pixels, int channels, const std::string& from, const std::string& to);

using Attributes = std::vector<std::pair<std::string, std::string>>;

// The first bytes of a file, read once (readMagic, file.cpp) to tell its format by its magic
// number: OpenEXR, KTX2, DDS (isOpenExr, isKtx2, isDds) or PNG.
struct Magic {
    unsigned char bytes[12] = {};
    std::size_t size = 0;  // how many the file has, at most 12
};
Magic readMagic(const std::string& path);

// A little-endian uint32 (every container and OpenEXR header field here is one).
inline std::uint32_t le32(const unsigned char* p) {
    return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
}

// OpenEXR files without OpenImageIO (exr.cpp). isOpenExr checks the magic number.
// readExr and writeExr follow oiio::Api::read and oiio::Api::write; `threads` sizes OpenEXR's
// thread pool (0 = all cores).
bool isOpenExr(const Magic& magic);
// `part` names the part of a multi-part file to read (an index or a name; "" chooses one).
bool readExr(const std::string& path, oiio::Header& header, const oiio::Allocate& allocate, int threads, bool& opened,
             std::string& error, const std::string& part = "");
// Every level of the first part of a tiled MIPMAP_LEVELS OpenEXR file as float images (R, G,
// B and A where present, else Y and A), with the header's string attributes; false with
// `error` for other files (readCubeMipChain, io.h).
bool readExrMipLevels(const std::string& path, std::vector<Image>& levels, oiio::Strings& strings, int threads,
                      std::string& error);
// writeExr writes to request.fd (request.name in messages); `options` give the thread count,
// compression and its level (WriteOptions). The pixels are request.pixels, or where that is
// null `rows` (converted to the file's pixel type a block of rows at a time).
struct RowSource;
// `mipLevels` (RowSource::mipLevels): a tiled file of those levels after level 0.
oiio::WriteStage writeExr(const oiio::WriteRequest& request, const WriteOptions& options, std::string& error,
                          const RowSource* rows = nullptr, const std::vector<Image>* mipLevels = nullptr);

// readImage with OpenEXR's thread count (ReadOptions::threads) and the part of a multi-part
// OpenEXR file (ReadOptions::part).
Image readImageFile(const std::string& path, const std::string& colorspace, int threads, FileInfo* info,
                    const std::string& part = "");

// A file written under a temporary name next to its final path, waiting for rename(2).
// `final` is where it goes (symbolic links resolved), `name` the path as the caller gave it.
struct PendingFile {
    std::string temp, final, name;
};

// The rows of an image to write, so that a layout whose rows each lie in one face (single,
// vstrip, OpenEXR's cube) is written from the map's faces without packing a copy: row(y, step)
// is the first of `width` texels of `channels` floats, `step` the floats from one texel to
// the next (negative where the row runs backwards). `contiguous` is the whole image in the
// usual order where it is one block (step = channels), else null.
struct RowSource {
    int width = 0, height = 0, channels = 0;
    std::function<const float*(int y, std::ptrdiff_t& step)> row;
    const float* contiguous = nullptr;
    // OpenEXR outputs: mip levels 1, 2, ... of the image, written with it as a tiled file of
    // OpenEXR's MIPMAP_LEVELS, ROUND_DOWN (level l is max(1, floor(size / 2^l)) on each axis;
    // every level OpenEXR's rule gives must be here). Null: one level, scanlines.
    const std::vector<Image>* mipLevels = nullptr;
};
RowSource rowsOf(const Image& image);

// Encodes and writes `rows` to a temporary sibling of `path` (format from the extension).
// Adds counts to `report`. On failure the temporary is removed and Error(Output) thrown.
PendingFile writeTemp(const RowSource& rows, const std::string& path, const WriteOptions& options,
                      const Attributes& attributes, WriteReport& report);
inline PendingFile writeTemp(const Image& image, const std::string& path, const WriteOptions& options,
                             const Attributes& attributes, WriteReport& report) {
    return writeTemp(rowsOf(image), path, options, attributes, report);
}
// Writes `bytes` (an encoded file) to a temporary sibling of `path`, every write checked; on
// failure the temporary is removed and Error(Output) thrown.
PendingFile writeBytesTemp(const std::vector<unsigned char>& bytes, const std::string& path, WriteReport& report);

// The mip levels 1, 2, ... for a tiled OpenEXR file of `given[0]` packed in `layout`
// (io/map_mips.cpp): the given levels (a prefiltered chain; or the map alone), then, while the
// faces halve, each level's texel the mean of its 2 x 2 children weighted by their exact solid
// angles (Mapping::texelSolidAngle); the levels OpenEXR's ROUND_DOWN rule continues with below
// the smallest map (a lat-long of 2 x 1, a cube of 1 x 1 faces) hold its mean over the sphere.
// Error(Usage) unless the maps are on the cell grid with face sizes that halve (powers of two),
// each given level half the one before.
std::vector<Image> exrMipLevels(std::span<const EnvMap> given, Layout layout, const std::string& path);
// The next mip level of a cell-grid map of any format by that rule (a texel of the face of size
// n / 2 covers exactly four of the face of size n), or an empty map where its faces do not halve.
EnvMap halveMap(const EnvMap& m);

// One level of a cube map for the texture containers: [face][(y * n + x) * 4 + channel], RGBA
// (grey replicated, alpha 1 where the map has none).
using CubeLevel = std::vector<std::vector<float>>;
// The levels to write: 1, or with `mips` the full chain (Error(Usage) unless the face size is
// a power of two); Error(Usage) for maps other than cell-grid cubes (io/cube_mips.cpp).
int cubeMipLevels(const EnvMap& map, const std::string& path, bool mips);
// Levels 0 .. levels - 1, each the solid-angle-weighted 2 x 2 reduction of the one before
// (cubeMipPyramid, io.h), as RGBA.
std::vector<CubeLevel> cubeMipChain(const EnvMap& map, int levels);
// A chain given level by level (writeCubeMipChain, io.h) as RGBA: Error(Usage) unless every
// level is a cell-grid cube with the channels of level 0 and faces half the size of the one above.
std::vector<CubeLevel> cubeLevelsOf(std::span<const EnvMap> levels, const std::string& path);

// How a texture container stores a texel (io/container_texels.cpp): RGBA or RGB half or float,
// or a packed float, little-endian.
enum class ContainerTexel { Rgba16f, Rgba32f, Rgb16f, Rgb32f, B10G11R11, E5B9G9R9 };
int texelBytes(ContainerTexel t);
int texelChannels(ContainerTexel t);  // 4 for RGBA, 3 otherwise
const char* texelTypeName(ContainerTexel t);  // FileInfo::pixelType: "half", "float", "b10g11r11", "e5b9g9r9"
// The texel of a write: `packed`, else RGBA half or float.
ContainerTexel containerTexelOf(const WriteOptions& options);

// Encodes container texels from RGBA floats, counting what the type cannot hold; counts and
// the rounding error are taken from the map's own level only (`level0`), as a half write
// counts its clamps once.
class TexelEncoder {
public:
    explicit TexelEncoder(ContainerTexel type) : type_(type) {}
    int bytes() const { return texelBytes(type_); }
    void put(const float* rgba, bool level0, unsigned char* out);
    void report(WriteReport& report, bool hadAlpha) const;

private:
    ContainerTexel type_;
    std::int64_t clampedHalf_ = 0, clamped_ = 0, negative_ = 0, nonFinite_ = 0;
    double maxRel_ = 0;
};
// RGBA floats from a stored texel (alpha 1 where the type has none).
void decodeTexel(ContainerTexel type, const unsigned char* in, float* rgba);

// What the two readers share: the header of the image they make, and one level read row by row
// (row y of face f at rowOffset(f, y) in the file, stored as image row f * height + y, or
// f * height + height - 1 - y with `flipRows`), decoded to the first `channels` of RGBA.
void containerHeader(oiio::Header& header, const char* fileFormat, std::uint32_t width, std::uint32_t height,
                     std::uint32_t faces, ContainerTexel type);
bool readContainerRows(std::istream& in, ContainerTexel type, std::uint32_t width, std::uint32_t height,
                       std::uint32_t faces, int channels, float* out,
                       const std::function<std::uint64_t(std::uint32_t face, std::uint32_t y)>& rowOffset, bool flipRows,
                       std::string& error);
// The texture containers as readers: the pixels of level 0, a cube map's six faces stacked as a
// vertical strip (+X .. -Z, each face as stored) with the tags envmap:format cube, layout
// vstrip, grid cell, or a 2D texture as its image. They follow oiio::Api::read. readDds returns
// false with `handled` false for a DDS whose texel format is not one of those above (block
// compressed and 8-bit ones), for the OpenImageIO module to read. `level` reads that mip level
// instead (faces max(1, size >> level); readCubeMipChain), and `levelCount`, when given,
// receives the file's number of levels once the header is read.
bool isKtx2(const Magic& magic);
bool isDds(const Magic& magic);
bool readKtx2(const std::string& path, oiio::Header& header, const oiio::Allocate& allocate, bool& opened,
              std::string& error, std::uint32_t level = 0, std::uint32_t* levelCount = nullptr);
bool readDds(const std::string& path, oiio::Header& header, const oiio::Allocate& allocate, bool& opened,
             std::string& error, bool& handled, std::uint32_t level = 0, std::uint32_t* levelCount = nullptr);

// The DDS file (DX10 header) of a cube map's levels (io/dds.cpp): `chain[0]` has n0 x n0 faces;
// `hasAlpha`: the map had an alpha channel (a packed format leaves it out, and says so).
std::vector<unsigned char> encodeDds(const std::vector<CubeLevel>& chain, int n0, const WriteOptions& options,
                                     WriteReport& report, bool hasAlpha);
// The KTX 2.0 file of a cube map's levels (io/ktx2.cpp), `hasAlpha` as for encodeDds.
std::vector<unsigned char> encodeKtx2(const std::vector<CubeLevel>& chain, int n0, const WriteOptions& options,
                                      WriteReport& report, bool hasAlpha);

// Renames every pending file into place, in order. If a rename fails, the temporaries not
// yet renamed are removed, the files of a set (more than one) renamed before it are restored
// from backup links made beforehand, and Error(Output) is thrown.
// Then removes the stale temporaries of earlier, killed writes of each file (see
// WriteReport::staleTempsRemoved), listing them in `report`.
void commit(const std::vector<PendingFile>& files, WriteReport* report = nullptr);
// Removes the temporaries (no throw).
void discard(const std::vector<PendingFile>& files) noexcept;

}  // namespace envmap::io
