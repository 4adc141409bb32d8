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
// Mip levels (WriteOptions::mips) are reduced in solid angle: each texel of level l + 1 is the
// mean of its 2 x 2 children at level l weighted by their exact solid angles
// (cube::Mapping::texelSolidAngle), so every level keeps the map's integral over each texel
// (a constant map stays constant; the white furnace holds at every level).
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

std::string quoted(const std::string& path) { return "'" + path + "'"; }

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

// One face of one level: n x n texels of 4 channels.
using Level = std::vector<std::vector<float>>;  // [face][(y * n + x) * 4 + c]

// Level 0 as RGBA: grey replicated, alpha 1 where the map has none.
Level rgbaOf(const EnvMap& map) {
    const int n = map.faceWidth(), c = map.channels();
    Level out(6, std::vector<float>(std::size_t(n) * std::size_t(n) * 4));
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const float* s = map.face(f).at(x, y);
                float* d = &out[std::size_t(f)][(std::size_t(y) * std::size_t(n) + std::size_t(x)) * 4];
                if (c <= 2) d[0] = d[1] = d[2] = s[0];
                else d[0] = s[0], d[1] = s[1], d[2] = s[2];
                d[3] = c == 2 ? s[1] : c == 4 ? s[3] : 1.0f;
            }
    return out;
}

// Level l + 1 from level l (size n, even): solid-angle-weighted means of 2 x 2 children.
Level reduce(const Level& fine, int n) {
    const int m = n / 2;
    std::vector<double> omega(std::size_t(n) * std::size_t(n));
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) omega[std::size_t(y) * n + x] = cube::Mapping::texelSolidAngle(Grid::Cell, n, x, y);
    Level out(6, std::vector<float>(std::size_t(m) * std::size_t(m) * 4));
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < m; ++y)
            for (int x = 0; x < m; ++x) {
                double acc[4] = {0, 0, 0, 0}, w = 0;
                for (int j = 0; j < 2; ++j)
                    for (int i = 0; i < 2; ++i) {
                        const int cx = 2 * x + i, cy = 2 * y + j;
                        const double o = omega[std::size_t(cy) * n + cx];
                        const float* s = &fine[std::size_t(f)][(std::size_t(cy) * std::size_t(n) + std::size_t(cx)) * 4];
                        for (int k = 0; k < 4; ++k) acc[k] += o * s[k];
                        w += o;
                    }
                float* d = &out[std::size_t(f)][(std::size_t(y) * std::size_t(m) + std::size_t(x)) * 4];
                for (int k = 0; k < 4; ++k) d[k] = float(acc[k] / w);
            }
    return out;
}

void keyValue(Bytes& b, const std::string& key, const std::string& value) {
    b.u32(std::uint32_t(key.size() + 1 + value.size() + 1));
    for (char ch : key) b.u8(static_cast<unsigned char>(ch));
    b.u8(0);
    for (char ch : value) b.u8(static_cast<unsigned char>(ch));
    b.u8(0);
    b.pad(4);
}

}  // namespace

std::vector<unsigned char> encodeKtx2(const EnvMap& map, const std::string& path, const WriteOptions& options,
                                      WriteReport& report) {
    if (map.format() != Format::Cube)
        throw Error(Error::Kind::Usage, quoted(path) + ": a KTX2 output holds a cube map; this map is " +
                                            std::string(toString(map.format())) + " (convert it --to cube)");
    if (map.grid() != Grid::Cell)
        throw Error(Error::Kind::Usage, quoted(path) + ": KTX2 cube maps sample on OpenGL's texel grid (cell); this map "
                                                       "has grid node (convert it with --grid cell)");
    const int n0 = map.faceWidth();
    int levels = 1;
    if (options.mips) {
        if (n0 & (n0 - 1))
            throw Error(Error::Kind::Usage, quoted(path) + ": --mips needs a power-of-two face size (each level half the "
                                                           "one above); this cube's faces are " + std::to_string(n0));
        while ((n0 >> (levels - 1)) > 1) ++levels;
    }
    const bool half = options.half;
    const std::uint32_t typeSize = half ? 2 : 4, texelBytes = 4 * typeSize;

    std::vector<Level> chain;
    chain.push_back(rgbaOf(map));
    for (int l = 1; l < levels; ++l) chain.push_back(reduce(chain.back(), n0 >> (l - 1)));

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
