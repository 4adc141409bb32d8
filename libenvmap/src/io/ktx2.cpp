// KTX 2.0 cube maps, written to the Khronos "KTX File Format Specification" version 2.0
// (identifier, header, level index, Data Format Descriptor, key/value data, levels from the
// smallest to the largest) with the descriptor of the Khronos Data Format Specification 1.3
// (one basic block, colour model RGBSDA, BT.709 primaries, linear transfer), in RGBA half or
// float or a packed float (io/packed_float.h); and read back, with the RGB half and float
// formats other tools write, as level 0 of an uncompressed cube map or 2D texture.
//
// Faces go in the specification's order +X, -X, +Y, -Y, +Z, -Z, each as this library stores
// it: the first row is t = 0 of OpenGL's and Vulkan's cube-map table (OpenGL 4.5 table 8.19,
// Vulkan "Cube Map Face Selection"), which is what a loader that uploads the rows as they
// come expects ("KTXorientation" "rd": s to the right, t down).
//
// Mip levels come from cubeMipChain (WriteOptions::mips, io/cube_mips.cpp) or are given level by
// level (writeCubeMipChain: the prefiltered chains of src/ibl/).
#include "io/io_internal.h"

#include "envmap/error.h"
#include "envmap/formats.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace envmap::io {

namespace {

const unsigned char kIdentifier[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};

// VkFormat values (Vulkan 1.0, "VkFormat").
constexpr std::uint32_t kVkR16G16B16Sfloat = 90, kVkR16G16B16A16Sfloat = 97, kVkR32G32B32Sfloat = 106,
                        kVkR32G32B32A32Sfloat = 109, kVkB10G11R11UfloatPack32 = 122, kVkE5B9G9R9UfloatPack32 = 123;

std::uint32_t vkFormatOf(ContainerTexel t) {
    switch (t) {
        case ContainerTexel::Rgba16f: return kVkR16G16B16A16Sfloat;
        case ContainerTexel::Rgba32f: return kVkR32G32B32A32Sfloat;
        case ContainerTexel::Rgb16f: return kVkR16G16B16Sfloat;
        case ContainerTexel::Rgb32f: return kVkR32G32B32Sfloat;
        case ContainerTexel::B10G11R11: return kVkB10G11R11UfloatPack32;
        case ContainerTexel::E5B9G9R9: return kVkE5B9G9R9UfloatPack32;
    }
    return 0;
}

std::optional<ContainerTexel> texelOfVkFormat(std::uint32_t f) {
    for (ContainerTexel t : {ContainerTexel::Rgba16f, ContainerTexel::Rgba32f, ContainerTexel::Rgb16f,
                             ContainerTexel::Rgb32f, ContainerTexel::B10G11R11, ContainerTexel::E5B9G9R9})
        if (vkFormatOf(t) == f) return t;
    return std::nullopt;
}

std::uint64_t le64(const unsigned char* p) { return std::uint64_t(le32(p)) | (std::uint64_t(le32(p + 4)) << 32); }

struct Bytes {
    std::vector<unsigned char> data;
    void u8(unsigned v) { data.push_back(static_cast<unsigned char>(v)); }
    void u16(unsigned v) { u8(v & 0xff), u8((v >> 8) & 0xff); }
    void u32(std::uint32_t v) {
        for (int i = 0; i < 4; ++i) u8((v >> (8 * i)) & 0xff);
    }
    void u64(std::uint64_t v) {
        for (int i = 0; i < 8; ++i) u8(unsigned((v >> (8 * i)) & 0xff));
    }
    void put32(std::size_t at, std::uint32_t v) {
        for (int i = 0; i < 4; ++i) data[at + std::size_t(i)] = static_cast<unsigned char>((v >> (8 * i)) & 0xff);
    }
    void put64(std::size_t at, std::uint64_t v) {
        for (int i = 0; i < 8; ++i) data[at + std::size_t(i)] = static_cast<unsigned char>((v >> (8 * i)) & 0xff);
    }
    void pad(std::size_t alignment) {
        while (data.size() % alignment) u8(0);
    }
};

void keyValue(Bytes& b, const std::string& key, const std::string& value) {
    b.u32(std::uint32_t(key.size() + 1 + value.size() + 1));
    for (char ch : key) b.u8(static_cast<unsigned char>(ch));
    b.u8(0);
    for (char ch : value) b.u8(static_cast<unsigned char>(ch));
    b.u8(0);
    b.pad(4);
}

// One sample of a basic descriptor block: bitOffset, bitLength - 1, channel type (channel id and
// qualifiers: 0x80 float, 0x40 signed, 0x20 exponent), sample position 0, lower and upper.
void sample(Bytes& b, unsigned offset, unsigned bits, unsigned channelType, std::uint32_t lower, std::uint32_t upper) {
    b.u16(offset);
    b.u8(bits - 1);
    b.u8(channelType);
    b.u32(0);
    b.u32(lower);
    b.u32(upper);
}

// The Data Format Descriptor (Khronos Data Format Specification 1.3): dfdTotalSize, then one
// basic descriptor block, colour model RGBSDA, BT.709 primaries, linear transfer, straight
// alpha, with one sample per channel (RGBA half or float: sign and float qualifiers, lower
// -1.0f, upper 1.0f; B10G11R11: float only, 0.0f to 1.0f) or, for the shared exponent, a
// mantissa sample (0 to 8448) and an exponent sample (bias 15 to 31) per channel, as the
// specification's E5B9G9R9 example gives.
void dataFormatDescriptor(Bytes& b, ContainerTexel type) {
    const unsigned samples = type == ContainerTexel::E5B9G9R9 ? 6 : texelChannels(type);
    const std::uint32_t blockSize = 24 + 16 * samples;
    b.u32(4 + blockSize);
    b.u32(0);                       // vendorId 0 (Khronos), descriptorType 0 (basic)
    b.u32(2u | (blockSize << 16));  // versionNumber 2 (KDF 1.3), descriptorBlockSize
    b.u8(1);                        // colorModel KHR_DF_MODEL_RGBSDA
    b.u8(1);                        // colorPrimaries KHR_DF_PRIMARIES_BT709
    b.u8(1);                        // transferFunction KHR_DF_TRANSFER_LINEAR
    b.u8(0);                        // flags: straight alpha
    b.u32(0);                       // texelBlockDimension0..3: 1 x 1 x 1 x 1
    b.u8(unsigned(texelBytes(type)));  // bytesPlane0
    for (int i = 1; i < 8; ++i) b.u8(0);
    constexpr unsigned kFloat = 0x80, kSigned = 0x40, kExponent = 0x20;
    switch (type) {
        case ContainerTexel::B10G11R11:
            sample(b, 0, 11, 0 | kFloat, 0, 0x3F800000u);
            sample(b, 11, 11, 1 | kFloat, 0, 0x3F800000u);
            sample(b, 22, 10, 2 | kFloat, 0, 0x3F800000u);
            return;
        case ContainerTexel::E5B9G9R9:
            for (unsigned c = 0; c < 3; ++c) {
                sample(b, 9 * c, 9, c, 0, 8448);
                sample(b, 27, 5, c | kExponent, 15, 31);
            }
            return;
        default: {
            const unsigned bits = unsigned(texelBytes(type) / texelChannels(type)) * 8;
            const unsigned ids[4] = {0, 1, 2, 15};  // R, G, B, A (KHR_DF_CHANNEL_RGBSDA_*)
            for (int c = 0; c < texelChannels(type); ++c)
                sample(b, unsigned(c) * bits, bits, ids[c] | kFloat | kSigned, 0xBF800000u, 0x3F800000u);
        }
    }
}

}  // namespace

std::vector<unsigned char> encodeKtx2(const std::vector<CubeLevel>& chain, int n0, const WriteOptions& options,
                                      WriteReport& report, bool hasAlpha) {
    const int levels = int(chain.size());
    const ContainerTexel type = containerTexelOf(options);
    TexelEncoder encoder(type);
    const std::uint32_t texelSize = std::uint32_t(encoder.bytes());

    Bytes b;
    b.data.assign(kIdentifier, kIdentifier + 12);
    b.u32(vkFormatOf(type));
    b.u32(type == ContainerTexel::Rgba16f ? 2 : 4);  // typeSize: of a channel, or of the packed word
    b.u32(std::uint32_t(n0));  // pixelWidth
    b.u32(std::uint32_t(n0));  // pixelHeight
    b.u32(0);                  // pixelDepth: not a 3D texture
    b.u32(0);                  // layerCount: not an array
    b.u32(6);                  // faceCount
    b.u32(std::uint32_t(levels));
    b.u32(0);  // supercompressionScheme: none
    const std::size_t index = b.data.size();
    for (int i = 0; i < 4; ++i) b.u32(0);  // dfdByteOffset, dfdByteLength, kvdByteOffset, kvdByteLength
    b.u64(0);                               // sgdByteOffset
    b.u64(0);                               // sgdByteLength
    const std::size_t levelIndex = b.data.size();
    for (int l = 0; l < levels; ++l) b.u64(0), b.u64(0), b.u64(0);

    const std::size_t dfd = b.data.size();
    dataFormatDescriptor(b, type);
    const std::size_t dfdLength = b.data.size() - dfd;

    // Key/value data, keys in byte order.
    const std::size_t kvd = b.data.size();
    keyValue(b, "KTXorientation", "rd");
    keyValue(b, "KTXwriter", "libenvmap " ENVMAP_VERSION);
    const std::size_t kvdLength = b.data.size() - kvd;

    b.put32(index, std::uint32_t(dfd));
    b.put32(index + 4, std::uint32_t(dfdLength));
    b.put32(index + 8, std::uint32_t(kvd));
    b.put32(index + 12, std::uint32_t(kvdLength));

    // Levels, the smallest first, each aligned to lcm(texel block size, 4): the texel size,
    // which is 4, 8 or 16 bytes here.
    for (int l = levels - 1; l >= 0; --l) {
        b.pad(texelSize);
        const std::size_t start = b.data.size();
        for (const auto& face : chain[std::size_t(l)]) {
            const std::size_t texels = face.size() / 4, at = b.data.size();
            b.data.resize(at + texels * texelSize);
            for (std::size_t t = 0; t < texels; ++t) encoder.put(&face[4 * t], l == 0, &b.data[at + t * texelSize]);
        }
        const std::uint64_t length = b.data.size() - start;
        b.put64(levelIndex + std::size_t(l) * 24, start);
        b.put64(levelIndex + std::size_t(l) * 24 + 8, length);
        b.put64(levelIndex + std::size_t(l) * 24 + 16, length);
    }
    encoder.report(report, hasAlpha);
    return std::move(b.data);
}

// ---------------------------------------------------------------------------------------------
// Reading: uncompressed (supercompressionScheme 0) 2D textures and cube maps of the float
// formats above and the RGB half and float ones, level 0 (or the level asked for) of layer 0.

bool isKtx2(const Magic& magic) { return magic.size >= 12 && std::memcmp(magic.bytes, kIdentifier, 12) == 0; }

bool readKtx2(const std::string& path, oiio::Header& header, const oiio::Allocate& allocate, bool& opened,
              std::string& error, std::uint32_t level, std::uint32_t* levelCount) {
    opened = false;
    std::ifstream in(path, std::ios::binary);
    in.seekg(0, std::ios::end);
    const std::uint64_t fileSize = std::uint64_t(std::max<std::streamoff>(in.tellg(), 0));
    in.seekg(0);
    unsigned char h[80];
    if (fileSize < 80 + 24 || !in.read(reinterpret_cast<char*>(h), 80) || std::memcmp(h, kIdentifier, 12) != 0) {
        error = "not a KTX 2.0 file (no identifier, or shorter than its header)";
        return false;
    }
    opened = true;
    const std::uint32_t vkFormat = le32(h + 12), width = le32(h + 20), height = le32(h + 24), depth = le32(h + 28),
                        layers = le32(h + 32), faces = le32(h + 36), levels = std::max(le32(h + 40), 1u),
                        scheme = le32(h + 44), kvdOffset = le32(h + 56), kvdLength = le32(h + 60);
    const std::optional<ContainerTexel> type = texelOfVkFormat(vkFormat);
    if (!type) {
        error = "KTX2 texel format VkFormat " + std::to_string(vkFormat) +
                " is not read; expected R16G16B16A16_SFLOAT (97), R32G32B32A32_SFLOAT (109), R16G16B16_SFLOAT (90), "
                "R32G32B32_SFLOAT (106), B10G11R11_UFLOAT_PACK32 (122) or E5B9G9R9_UFLOAT_PACK32 (123)";
        return false;
    }
    if (scheme != 0) {
        error = "supercompression scheme " + std::to_string(scheme) +
                " (BasisLZ, Zstandard or ZLIB) is not read; expected an uncompressed file (scheme 0)";
        return false;
    }
    if (depth > 0) {
        error = "a 3D texture (pixelDepth " + std::to_string(depth) + "); expected a 2D texture or a cube map";
        return false;
    }
    if (faces != 1 && faces != 6) {
        error = "faceCount " + std::to_string(faces) + "; expected 1 or 6";
        return false;
    }
    if (width == 0 || height == 0 || width > (1u << 20) || height > (1u << 20) || (faces == 6 && width != height)) {
        error = "pixel size " + std::to_string(width) + "x" + std::to_string(height) +
                (faces == 6 ? "; a cube map's faces are square" : "; expected 1 to 2^20 per side");
        return false;
    }
    if (levels > 32 || fileSize < 80 + std::uint64_t(levels) * 24) {
        error = "levelCount " + std::to_string(levels) + " does not fit the file; it is truncated or corrupt";
        return false;
    }
    if (levelCount) *levelCount = levels;
    if (level >= levels) {
        error = "no level " + std::to_string(level) + " (levelCount " + std::to_string(levels) + ")";
        return false;
    }
    const std::uint32_t w = std::max(width >> level, 1u), hl = std::max(height >> level, 1u);
    unsigned char entry[24];
    in.seekg(80 + std::streamoff(level) * 24);
    in.read(reinterpret_cast<char*>(entry), 24);
    const std::uint64_t offset = le64(entry), length = le64(entry + 8);
    const std::uint64_t texel = std::uint64_t(texelBytes(*type));
    const std::uint64_t faceBytes = std::uint64_t(w) * hl * texel;
    const std::uint64_t layerCount = std::max(layers, 1u);
    if (offset > fileSize || length > fileSize - offset || length != faceBytes * faces * layerCount) {
        error = "level " + std::to_string(level) + " holds " + std::to_string(length) + " bytes at offset " + std::to_string(offset) + " of " +
                std::to_string(fileSize) + "; expected " + std::to_string(faceBytes * faces * layerCount) +
                " bytes within the file; it is truncated or corrupt";
        return false;
    }

    // KTXorientation: a 2D texture whose rows go up ("ru") is read bottom row first.
    bool rowsUp = false;
    if (kvdLength > 0 && kvdLength <= (1u << 20) && std::uint64_t(kvdOffset) + kvdLength <= fileSize) {
        std::vector<char> kvd(kvdLength);
        in.seekg(kvdOffset);
        if (in.read(kvd.data(), kvdLength))
            for (std::size_t at = 0; at + 4 <= kvd.size();) {
                const std::uint32_t size = le32(reinterpret_cast<const unsigned char*>(&kvd[at]));
                if (size > kvd.size() - at - 4) break;
                const std::string pair(&kvd[at + 4], size);
                const std::size_t nul = pair.find('\0');
                if (nul != std::string::npos && pair.substr(0, nul) == "KTXorientation")
                    rowsUp = pair.size() > nul + 2 && pair[nul + 2] == 'u';
                at += 4 + ((size + 3) & ~3u);
            }
    }

    containerHeader(header, "ktx2", w, hl, faces, *type);
    if (faces == 6 && rowsUp)
        header.notes.push_back("KTXorientation says rows go up; cube faces are read as stored (KTX and Vulkan's face table)");
    if (layers > 1) header.notes.push_back("an array of " + std::to_string(layers) + " layers: layer 0 read");
    int channels = 0;
    float* out = allocate(header, channels);
    if (!out) return true;
    return readContainerRows(
        in, *type, w, hl, faces, channels, out,
        [&](std::uint32_t f, std::uint32_t y) { return offset + (std::uint64_t(f) * hl + y) * w * texel; },
        faces == 1 && rowsUp, error);
}

}  // namespace envmap::io
