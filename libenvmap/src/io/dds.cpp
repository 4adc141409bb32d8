// DDS cube maps with the DX10 header, written to Microsoft's "DDS" programming guide
// (DDS_HEADER, DDS_PIXELFORMAT with the 'DX10' FourCC, DDS_HEADER_DXT10): DXGI_FORMAT_
// R16G16B16A16_FLOAT, or R32G32B32A32_FLOAT for float; the cube-map caps and miscFlag
// D3D10_RESOURCE_MISC_TEXTURECUBE; faces +X, -X, +Y, -Y, +Z, -Z, each followed by its mip
// chain, rows top first. Direct3D selects cube faces and their texel axes as OpenGL does
// ("Cubic Environment Mapping (Direct3D 9)", the same face table as OpenGL 4.5 table 8.19 with
// v down each stored face), so the faces are written as this library stores them.
#include "io/io_internal.h"

#include "envmap/error.h"

#include <Imath/half.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace envmap::io {

namespace {

constexpr std::uint32_t kDxgiR32G32B32A32Float = 2, kDxgiR16G16B16A16Float = 10;

}  // namespace

std::vector<unsigned char> encodeDds(const std::vector<CubeLevel>& chain, int n, const WriteOptions& options,
                                     WriteReport& report) {
    const int levels = int(chain.size());
    const bool half = options.half;
    const std::uint32_t texelBytes = half ? 8 : 16;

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
    u32(half ? kDxgiR16G16B16A16Float : kDxgiR32G32B32A32Float);
    u32(3);    // D3D10_RESOURCE_DIMENSION_TEXTURE2D
    u32(0x4);  // D3D10_RESOURCE_MISC_TEXTURECUBE
    u32(1);    // arraySize: one cube
    u32(1);    // miscFlags2: DDS_ALPHA_MODE_STRAIGHT

    for (int f = 0; f < 6; ++f)
        for (int l = 0; l < levels; ++l)
            for (float v : chain[std::size_t(l)][std::size_t(f)]) {
                if (half) {
                    if (std::isfinite(v) && std::abs(v) > 65504.0f) {
                        report.clampedHalf += l == 0;  // counted once, at the map's own level
                        v = std::copysign(65504.0f, v);
                    }
                    const std::uint16_t h = ::half(v).bits();
                    b.push_back(static_cast<unsigned char>(h & 0xff));
                    b.push_back(static_cast<unsigned char>(h >> 8));
                } else {
                    std::uint32_t bits;
                    std::memcpy(&bits, &v, 4);
                    u32(bits);
                }
            }
    return b;
}

}  // namespace envmap::io
