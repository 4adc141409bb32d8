// Private pieces of the file layer shared by src/io/*.cpp (no OIIO/OCIO types here either).
#pragma once

#include "envmap/envmap.h"
#include "envmap/image.h"
#include "envmap/io.h"
#include "oiio/api.h"

#include <cstddef>
#include <functional>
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

// OpenEXR files without OpenImageIO (exr.cpp). isOpenExr checks the magic number.
// readExr and writeExr follow oiio::Api::read and oiio::Api::write; `threads` sizes OpenEXR's
// thread pool (0 = all cores).
bool isOpenExr(const std::string& path);
// `part` names the part of a multi-part file to read (an index or a name; "" chooses one).
bool readExr(const std::string& path, oiio::Header& header, const oiio::Allocate& allocate, int threads, bool& opened,
             std::string& error, const std::string& part = "");
// writeExr writes to request.fd (request.name in messages); `options` give the thread count,
// compression and its level (WriteOptions). The pixels are request.pixels, or where that is
// null `rows` (converted to the file's pixel type a block of rows at a time).
struct RowSource;
oiio::WriteStage writeExr(const oiio::WriteRequest& request, const WriteOptions& options, std::string& error,
                          const RowSource* rows = nullptr);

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

// The DDS file (DX10 header) of a cube map's levels (io/dds.cpp): `chain[0]` has n0 x n0 faces.
std::vector<unsigned char> encodeDds(const std::vector<CubeLevel>& chain, int n0, const WriteOptions& options,
                                     WriteReport& report);
// The KTX 2.0 file of a cube map's levels (io/ktx2.cpp).
std::vector<unsigned char> encodeKtx2(const std::vector<CubeLevel>& chain, int n0, const WriteOptions& options,
                                      WriteReport& report);

// A mip-mapped OpenEXR cube (io/exr.cpp): one tiled part, MIPMAP_LEVELS with ROUND_DOWN, level l
// the faces of levels[l] stacked top to bottom (a vstrip) as the map stores them, and the
// levels OpenEXR's chain holds beyond the given ones (down to 1 x 1) each the 2 x 2 box mean of
// the level above. `attributes` become string attributes.
std::vector<unsigned char> encodeExrMipChain(std::span<const EnvMap> levels, const std::string& path,
                                             const Attributes& attributes, const WriteOptions& options,
                                             WriteReport& report);

// Renames every pending file into place, in order. If a rename fails, the temporaries not
// yet renamed are removed, the files of a set (more than one) renamed before it are restored
// from backup links made beforehand, and Error(Output) is thrown.
// Then removes the stale temporaries of earlier, killed writes of each file (see
// WriteReport::staleTempsRemoved), listing them in `report`.
void commit(const std::vector<PendingFile>& files, WriteReport* report = nullptr);
// Removes the temporaries (no throw).
void discard(const std::vector<PendingFile>& files) noexcept;

}  // namespace envmap::io
