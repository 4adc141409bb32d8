// KTX 2.0 cube maps, written to the Khronos "KTX File Format Specification" version 2.0
// (identifier, header, level index, Data Format Descriptor, key/value data, levels from the
// smallest to the largest) with the descriptor of the Khronos Data Format Specification 1.3
// (one basic block, colour model RGBSDA, BT.709 primaries, linear transfer).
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

#include <Imath/half.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace envmap::io {

namespace {

constexpr std::uint32_t kVkR16G16B16A16Sfloat = 97;   // VkFormat (Vulkan 1.0)
constexpr std::uint32_t kVkR32G32B32A32Sfloat = 109;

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

}  // namespace

std::vector<unsigned char> encodeKtx2(const std::vector<CubeLevel>& chain, int n0, const WriteOptions& options,
                                      WriteReport& report) {
    const int levels = int(chain.size());
    const bool half = options.half;
    const std::uint32_t typeSize = half ? 2 : 4, texelBytes = 4 * typeSize;

    Bytes b;
    static const unsigned char kIdentifier[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};
    b.data.assign(kIdentifier, kIdentifier + 12);
    b.u32(half ? kVkR16G16B16A16Sfloat : kVkR32G32B32A32Sfloat);
    b.u32(typeSize);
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

    // Data Format Descriptor: dfdTotalSize, then one basic descriptor block with 4 samples.
    const std::size_t dfd = b.data.size();
    const std::uint32_t blockSize = 24 + 16 * 4;
    b.u32(4 + blockSize);
    b.u32(0);                        // vendorId 0 (Khronos), descriptorType 0 (basic)
    b.u32(2u | (blockSize << 16));   // versionNumber 2 (KDF 1.3), descriptorBlockSize
    b.u8(1);                         // colorModel KHR_DF_MODEL_RGBSDA
    b.u8(1);                         // colorPrimaries KHR_DF_PRIMARIES_BT709
    b.u8(1);                         // transferFunction KHR_DF_TRANSFER_LINEAR
    b.u8(0);                         // flags: straight alpha
    b.u32(0);                        // texelBlockDimension0..3: 1 x 1 x 1 x 1
    b.u8(texelBytes);                // bytesPlane0
    for (int i = 1; i < 8; ++i) b.u8(0);
    const unsigned channelIds[4] = {0, 1, 2, 15};  // R, G, B, A (KHR_DF_CHANNEL_RGBSDA_*)
    for (int c = 0; c < 4; ++c) {
        const unsigned bits = 8 * typeSize;
        // bitOffset, bitLength - 1, channelType with the float and signed qualifiers
        b.u16(unsigned(c) * bits);
        b.u8(bits - 1);
        b.u8(channelIds[c] | 0x80u | 0x40u);
        b.u32(0);            // samplePosition0..3
        b.u32(0xBF800000u);  // sampleLower: -1.0f
        b.u32(0x3F800000u);  // sampleUpper: 1.0f
    }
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

    // Levels, the smallest first, each aligned to lcm(texel block size, 4) = the texel size.
    for (int l = levels - 1; l >= 0; --l) {
        b.pad(texelBytes);
        const std::size_t start = b.data.size();
        for (const auto& face : chain[std::size_t(l)])
            for (float v : face) {
                if (half) {
                    if (std::isfinite(v) && std::abs(v) > 65504.0f) {
                        report.clampedHalf += l == 0;  // counted once, at the map's own level
                        v = std::copysign(65504.0f, v);
                    }
                    b.u16(::half(v).bits());
                } else {
                    std::uint32_t bits;
                    std::memcpy(&bits, &v, 4);
                    b.u32(bits);
                }
            }
        const std::uint64_t length = b.data.size() - start;
        b.put64(levelIndex + std::size_t(l) * 24, start);
        b.put64(levelIndex + std::size_t(l) * 24 + 8, length);
        b.put64(levelIndex + std::size_t(l) * 24 + 16, length);
    }
    return std::move(b.data);
}

}  // namespace envmap::io
