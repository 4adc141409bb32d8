// DDS cube maps with the DX10 header, written to Microsoft's "DDS" programming guide
// (DDS_HEADER, DDS_PIXELFORMAT with the 'DX10' FourCC, DDS_HEADER_DXT10): DXGI_FORMAT_
// R16G16B16A16_FLOAT, R32G32B32A32_FLOAT for float, R11G11B10_FLOAT or R9G9B9E5_SHAREDEXP for
// the packed floats (io/packed_float.h); the cube-map caps and miscFlag
// D3D10_RESOURCE_MISC_TEXTURECUBE; faces +X, -X, +Y, -Y, +Z, -Z, each followed by its mip
// chain, rows top first. Direct3D selects cube faces and their texel axes as OpenGL does
// ("Cubic Environment Mapping (Direct3D 9)", the same face table as OpenGL 4.5 table 8.19 with
// v down each stored face), so the faces are written as this library stores them.
#include "io/io_internal.h"

#include "envmap/error.h"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace envmap::io {

namespace {

// DXGI_FORMAT values ("DXGI_FORMAT enumeration") and the legacy D3DFMT FourCCs of the same texels.
constexpr std::uint32_t kDxgiR32G32B32A32Float = 2, kDxgiR32G32B32Float = 6, kDxgiR16G16B16A16Float = 10,
                        kDxgiR11G11B10Float = 26, kDxgiR9G9B9E5SharedExp = 67;
constexpr std::uint32_t kD3dfmtA16B16G16R16F = 113, kD3dfmtA32B32G32R32F = 116;

std::uint32_t dxgiFormatOf(ContainerTexel t) {
    switch (t) {
        case ContainerTexel::Rgba16f: return kDxgiR16G16B16A16Float;
        case ContainerTexel::Rgba32f: return kDxgiR32G32B32A32Float;
        case ContainerTexel::Rgb32f: return kDxgiR32G32B32Float;
        case ContainerTexel::B10G11R11: return kDxgiR11G11B10Float;
        case ContainerTexel::E5B9G9R9: return kDxgiR9G9B9E5SharedExp;
        case ContainerTexel::Rgb16f: return 0;  // DXGI has no three-channel half format
    }
    return 0;
}


}  // namespace

std::vector<unsigned char> encodeDds(const std::vector<CubeLevel>& chain, int n, const WriteOptions& options,
                                     WriteReport& report, bool hasAlpha) {
    const int levels = int(chain.size());
    const ContainerTexel type = containerTexelOf(options);
    TexelEncoder encoder(type);
    const std::uint32_t texelBytes = std::uint32_t(encoder.bytes());

    std::vector<unsigned char> b;
    auto u32 = [&](std::uint32_t v) {
        for (int i = 0; i < 4; ++i) b.push_back(static_cast<unsigned char>((v >> (8 * i)) & 0xff));
    };
    u32(0x20534444u);  // "DDS "
    // DDS_HEADER
    u32(124);
    const std::uint32_t caps = 0x1, height = 0x2, width = 0x4, pitch = 0x8, pixelFormat = 0x1000, mipCount = 0x20000;
    u32(caps | height | width | pitch | pixelFormat | (levels > 1 ? mipCount : 0));
    u32(std::uint32_t(n));               // dwHeight
    u32(std::uint32_t(n));               // dwWidth
    u32(std::uint32_t(n) * texelBytes);  // dwPitchOrLinearSize: bytes per row
    u32(0);                              // dwDepth
    u32(std::uint32_t(levels));          // dwMipMapCount
    for (int i = 0; i < 11; ++i) u32(0);  // dwReserved1
    // DDS_PIXELFORMAT: the format is in the DX10 header
    u32(32);
    u32(0x4);          // DDPF_FOURCC
    u32(0x30315844u);  // "DX10"
    for (int i = 0; i < 5; ++i) u32(0);  // bit count and masks
    const std::uint32_t texture = 0x1000, complex = 0x8, mipmap = 0x400000;
    u32(texture | complex | (levels > 1 ? mipmap : 0));  // dwCaps
    u32(0x200u | 0xFC00u);  // dwCaps2: DDSCAPS2_CUBEMAP and all six faces
    u32(0);                 // dwCaps3
    u32(0);                 // dwCaps4
    u32(0);                 // dwReserved2
    // DDS_HEADER_DXT10
    u32(dxgiFormatOf(type));
    u32(3);    // D3D10_RESOURCE_DIMENSION_TEXTURE2D
    u32(0x4);  // D3D10_RESOURCE_MISC_TEXTURECUBE
    u32(1);    // arraySize: one cube
    u32(1);    // miscFlags2: DDS_ALPHA_MODE_STRAIGHT

    for (int f = 0; f < 6; ++f)
        for (int l = 0; l < levels; ++l) {
            const std::vector<float>& face = chain[std::size_t(l)][std::size_t(f)];
            const std::size_t texels = face.size() / 4, at = b.size();
            b.resize(at + texels * texelBytes);
            for (std::size_t t = 0; t < texels; ++t) encoder.put(&face[4 * t], l == 0, &b[at + t * texelBytes]);
        }
    encoder.report(report, hasAlpha);
    return b;
}

// ---------------------------------------------------------------------------------------------
// Reading: the DX10 header's float formats above, or the legacy FourCCs 113 and 116
// (D3DFMT_A16B16G16R16F, D3DFMT_A32B32G32R32F: the same texels); level 0 of the first array
// element (or the level asked for). Mip levels follow dwMipMapCount (0 read as 1, as Microsoft's
// DDSTextureLoader does).

bool isDds(const Magic& magic) { return magic.size >= 4 && le32(magic.bytes) == 0x20534444u; }  // "DDS "

bool readDds(const std::string& path, oiio::Header& header, const oiio::Allocate& allocate, bool& opened,
             std::string& error, bool& handled, std::uint32_t level, std::uint32_t* levelCount) {
    opened = false;
    handled = true;
    std::ifstream in(path, std::ios::binary);
    in.seekg(0, std::ios::end);
    const std::uint64_t fileSize = std::uint64_t(std::max<std::streamoff>(in.tellg(), 0));
    in.seekg(0);
    unsigned char h[148] = {};
    if (fileSize < 128 || !in.read(reinterpret_cast<char*>(h), 128) || le32(h) != 0x20534444u || le32(h + 4) != 124 ||
        le32(h + 76) != 32) {
        error = "not a DDS file (magic, DDS_HEADER or DDS_PIXELFORMAT size wrong, or shorter than its header)";
        return false;
    }
    opened = true;
    const std::uint32_t height = le32(h + 12), width = le32(h + 16), mips = std::max(le32(h + 28), 1u),
                        pfFlags = le32(h + 80), fourCC = le32(h + 84), caps2 = le32(h + 112);
    const bool dx10 = (pfFlags & 0x4) && fourCC == 0x30315844u;
    std::uint64_t dataStart = 128;
    std::optional<ContainerTexel> type;
    bool cube = (caps2 & 0x200) != 0;
    std::uint32_t arraySize = 1;
    if (dx10) {
        if (fileSize < 148 || !in.read(reinterpret_cast<char*>(h + 128), 20)) {
            error = "the file ends inside its DDS_HEADER_DXT10";
            return false;
        }
        dataStart = 148;
        const std::uint32_t dxgi = le32(h + 128), dimension = le32(h + 132);
        for (ContainerTexel t : {ContainerTexel::Rgba16f, ContainerTexel::Rgba32f, ContainerTexel::Rgb32f,
                                 ContainerTexel::B10G11R11, ContainerTexel::E5B9G9R9})
            if (dxgiFormatOf(t) == dxgi) type = t;
        if (dimension == 4) {
            error = "a 3D texture (D3D10_RESOURCE_DIMENSION_TEXTURE3D); expected a 2D texture or a cube map";
            return false;
        }
        cube = cube || (le32(h + 136) & 0x4);
        arraySize = std::max(le32(h + 140), 1u);
    } else if (pfFlags & 0x4) {
        if (fourCC == kD3dfmtA16B16G16R16F) type = ContainerTexel::Rgba16f;
        if (fourCC == kD3dfmtA32B32G32R32F) type = ContainerTexel::Rgba32f;
    }
    if (!type) {  // block-compressed and 8-bit formats: OpenImageIO's reader
        handled = false;
        return false;
    }
    if (caps2 & 0x200000) {
        error = "a volume texture (DDSCAPS2_VOLUME); expected a 2D texture or a cube map";
        return false;
    }
    if (cube && !dx10 && (caps2 & 0xFC00) != 0xFC00) {
        error = "a cube map without all six faces (dwCaps2 " + std::to_string(caps2) + "); expected all six";
        return false;
    }
    const std::uint32_t faces = cube ? 6 : 1;
    if (width == 0 || height == 0 || width > (1u << 20) || height > (1u << 20) || (cube && width != height) || mips > 32) {
        error = "size " + std::to_string(width) + "x" + std::to_string(height) + " with " + std::to_string(mips) +
                " mip levels" + (cube ? "; a cube map's faces are square" : "; expected 1 to 2^20 per side");
        return false;
    }
    const std::uint64_t texel = std::uint64_t(texelBytes(*type));
    std::uint64_t chain = 0;  // one face (array element) with its mip levels
    for (std::uint32_t l = 0; l < mips; ++l)
        chain += std::uint64_t(std::max(width >> l, 1u)) * std::max(height >> l, 1u) * texel;
    if (fileSize < dataStart + chain * faces) {
        error = "the header gives " + std::to_string(faces) + " face(s) of " + std::to_string(width) + "x" +
                std::to_string(height) + " with " + std::to_string(mips) + " mip level(s), " +
                std::to_string(chain * faces) + " bytes, but the file holds " + std::to_string(fileSize - dataStart) +
                " after its header; it is truncated or corrupt";
        return false;
    }

    if (levelCount) *levelCount = mips;
    if (level >= mips) {
        error = "no level " + std::to_string(level) + " (dwMipMapCount " + std::to_string(mips) + ")";
        return false;
    }
    std::uint64_t levelStart = 0;  // within a face's chain
    for (std::uint32_t l = 0; l < level; ++l)
        levelStart += std::uint64_t(std::max(width >> l, 1u)) * std::max(height >> l, 1u) * texel;
    const std::uint32_t w = std::max(width >> level, 1u), hl = std::max(height >> level, 1u);
    containerHeader(header, "dds", w, hl, faces, *type);
    if (arraySize > 1)
        header.notes.push_back("an array of " + std::to_string(arraySize) + (cube ? " cube maps" : " textures") +
                               ": the first read");
    int channels = 0;
    float* out = allocate(header, channels);
    if (!out) return true;
    return readContainerRows(
        in, *type, w, hl, faces, channels, out,
        [&](std::uint32_t f, std::uint32_t y) { return dataStart + f * chain + levelStart + std::uint64_t(y) * w * texel; },
        false,
        error);
}

}  // namespace envmap::io
