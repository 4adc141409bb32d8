// Texture-container cube maps. KTX 2.0 (libenvmap/src/io/ktx2.cpp), read back two ways: by a reader written here
// from the KTX 2.0 specification (header, level index, alignment, Data Format Descriptor,
// key/value data, texels) and by ktx-parse, an independent reader (tests/ktx/, installed by
// scripts/test; skipped where it is not installed unless ENVMAP_REQUIRE_KTX_PARSE=1). DDS
// (libenvmap/src/io/dds.cpp) by the layout of Microsoft's reference, against the KTX2 texels.
#include "support/cli_run.h"
#include "support/packed_reference.h"

#include <envmap/formats.h>
#include <envmap/io.h>

#include <Imath/half.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <tuple>
#include <vector>

using namespace envmap;
namespace fs = std::filesystem;
using test::q;
using test::Result;
using test::TempDir;

namespace {

Result envmapRun(const std::string& args, const TempDir& dir) { return test::runProgram(ENVMAP_CLI, args, dir); }

std::vector<unsigned char> readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::uint32_t u32(const std::vector<unsigned char>& b, std::size_t at) {
    return std::uint32_t(b.at(at)) | std::uint32_t(b.at(at + 1)) << 8 | std::uint32_t(b.at(at + 2)) << 16 |
           std::uint32_t(b.at(at + 3)) << 24;
}
std::uint64_t u64(const std::vector<unsigned char>& b, std::size_t at) {
    return std::uint64_t(u32(b, at)) | std::uint64_t(u32(b, at + 4)) << 32;
}

struct Ktx2 {
    std::uint32_t vkFormat = 0, typeSize = 0, width = 0, height = 0, depth = 0, layers = 0, faces = 0, levelCount = 0;
    struct Level {
        std::uint64_t offset, length;
    };
    std::vector<Level> levels;
    std::vector<unsigned char> bytes;
    bool packed() const { return vkFormat == 122 || vkFormat == 123; }
    std::size_t texelBytes() const { return packed() ? 4 : 4 * std::size_t(typeSize); }
    // Texel channel k of (face, x, y) at level l, as float (alpha 1 in a packed format).
    float texel(int l, int face, int x, int y, int k) const {
        const int n = int(width >> l);
        if (packed()) {
            const std::size_t at = levels[std::size_t(l)].offset + ((std::size_t(face) * n + std::size_t(y)) * n + std::size_t(x)) * 4;
            if (k == 3) return 1.0f;
            return float(vkFormat == 122 ? test::b10g11r11Value(u32(bytes, at), k) : test::e5b9g9r9Value(u32(bytes, at), k));
        }
        const std::size_t i = ((std::size_t(face) * n + std::size_t(y)) * n + std::size_t(x)) * 4 + std::size_t(k);
        const std::size_t at = levels[std::size_t(l)].offset + i * typeSize;
        if (typeSize == 2) {
            half h;
            h.setBits(std::uint16_t(bytes.at(at) | bytes.at(at + 1) << 8));
            return float(h);
        }
        const std::uint32_t bits = u32(bytes, at);
        float f;
        std::memcpy(&f, &bits, 4);
        return f;
    }
};

// The file read by the KTX 2.0 specification, every structural rule checked on the way.
Ktx2 parse(const std::string& path) {
    Ktx2 k;
    k.bytes = readBytes(path);
    const auto& b = k.bytes;
    static const unsigned char id[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};
    EXPECT_EQ(std::memcmp(b.data(), id, 12), 0) << "identifier";
    k.vkFormat = u32(b, 12), k.typeSize = u32(b, 16), k.width = u32(b, 20), k.height = u32(b, 24);
    k.depth = u32(b, 28), k.layers = u32(b, 32), k.faces = u32(b, 36), k.levelCount = u32(b, 40);
    EXPECT_EQ(u32(b, 44), 0u) << "supercompression";
    const std::uint32_t dfdOffset = u32(b, 48), dfdLength = u32(b, 52), kvdOffset = u32(b, 56), kvdLength = u32(b, 60);
    EXPECT_EQ(u64(b, 64), 0u);
    EXPECT_EQ(u64(b, 72), 0u);
    const std::size_t texelBytes = k.texelBytes();
    std::uint64_t previousOffset = b.size();
    for (std::uint32_t l = 0; l < k.levelCount; ++l) {
        const std::size_t at = 80 + 24 * std::size_t(l);
        const Ktx2::Level lv{u64(b, at), u64(b, at + 8)};
        EXPECT_EQ(u64(b, at + 16), lv.length) << "uncompressedByteLength, level " << l;
        const std::uint64_t n = k.width >> l;
        EXPECT_EQ(lv.length, n * n * k.faces * texelBytes) << "level " << l;
        EXPECT_EQ(lv.offset % texelBytes, 0u) << "alignment, level " << l;
        EXPECT_LT(lv.offset, previousOffset) << "levels are stored from the smallest, level " << l;
        EXPECT_LE(lv.offset + lv.length, b.size());
        previousOffset = lv.offset;
        k.levels.push_back(lv);
    }
    // Data Format Descriptor: one basic block, RGBSDA, BT.709, linear; four float samples (RGBA
    // half or float), three unsigned float ones (B10G11R11) or a mantissa and an exponent
    // sample per channel (E5B9G9R9), as the Khronos Data Format Specification 1.3 describes
    // these formats.
    EXPECT_EQ(dfdOffset, 80 + 24 * k.levelCount);
    EXPECT_EQ(u32(b, dfdOffset), dfdLength);
    const std::size_t blk = dfdOffset + 4;
    const unsigned samples = k.vkFormat == 122 ? 3 : k.vkFormat == 123 ? 6 : 4;
    EXPECT_EQ(u32(b, blk), 0u);                           // Khronos, basic
    EXPECT_EQ(u32(b, blk + 4) & 0xffff, 2u);              // KDF 1.3
    EXPECT_EQ(u32(b, blk + 4) >> 16, 24u + 16u * samples);  // block size
    EXPECT_EQ(dfdLength, 4u + 24u + 16u * samples);
    EXPECT_EQ(b.at(blk + 8), 1);                          // KHR_DF_MODEL_RGBSDA
    EXPECT_EQ(b.at(blk + 9), 1);                          // BT.709
    EXPECT_EQ(b.at(blk + 10), 1);                         // linear
    EXPECT_EQ(b.at(blk + 16), texelBytes);                // bytesPlane0
    struct Sample {
        unsigned offset, bits, channelType;
        std::uint32_t lower, upper;
    };
    std::vector<Sample> want;
    if (k.vkFormat == 122) {
        want = {{0, 11, 0x80, 0, 0x3F800000u}, {11, 11, 0x81, 0, 0x3F800000u}, {22, 10, 0x82, 0, 0x3F800000u}};
    } else if (k.vkFormat == 123) {
        for (unsigned c = 0; c < 3; ++c) {
            want.push_back({9 * c, 9, c, 0, 8448});
            want.push_back({27, 5, c | 0x20u, 15, 31});
        }
    } else {
        const unsigned ids[4] = {0, 1, 2, 15};
        for (unsigned c = 0; c < 4; ++c) want.push_back({c * 8 * k.typeSize, 8 * k.typeSize, ids[c] | 0xC0u, 0xBF800000u, 0x3F800000u});
    }
    for (std::size_t s = 0; s < want.size(); ++s) {
        const std::size_t at = blk + 24 + 16 * s;
        EXPECT_EQ(u32(b, at) & 0xffff, want[s].offset) << "bitOffset " << s;
        EXPECT_EQ(b.at(at + 2), want[s].bits - 1) << "bitLength " << s;
        EXPECT_EQ(b.at(at + 3), want[s].channelType) << "channel type " << s;
        EXPECT_EQ(u32(b, at + 8), want[s].lower) << "sampleLower " << s;
        EXPECT_EQ(u32(b, at + 12), want[s].upper) << "sampleUpper " << s;
    }
    // Key/value data: NUL-terminated keys in byte order, each entry padded to 4 bytes.
    EXPECT_EQ(kvdOffset, dfdOffset + dfdLength);
    std::vector<std::string> keys;
    for (std::size_t at = kvdOffset; at < kvdOffset + kvdLength;) {
        const std::uint32_t len = u32(b, at);
        const std::string entry(reinterpret_cast<const char*>(&b.at(at + 4)), len);
        keys.push_back(entry.substr(0, entry.find('\0')));
        if (keys.back() == "KTXorientation") {
            EXPECT_EQ(entry.substr(entry.find('\0') + 1), std::string("rd") + '\0');
        }
        at += 4 + (len + 3) / 4 * 4;
    }
    EXPECT_TRUE(std::is_sorted(keys.begin(), keys.end()));
    EXPECT_NE(std::find(keys.begin(), keys.end(), "KTXorientation"), keys.end());
    return k;
}

// A cube whose texels differ, with values past half's range at a few places.
EnvMap patternCube(int n, int channels) {
    EnvMap m(Format::Cube, n, channels);
    auto& px = m.storage().pixels();
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = float((i * 2654435761u) % 1000) / 37.0f;
    return m;
}

// The mip chain in double, RGBA (grey replicated, alpha 1 where absent): level 0 the map,
// each further level the solid-angle-weighted mean of its 2 x 2 children.
std::vector<std::vector<double>> referenceChain(const EnvMap& m, int levels) {
    const int n = m.faceWidth(), channels = m.channels();
    std::vector<std::vector<double>> ref(static_cast<std::size_t>(levels));
    ref[0].resize(std::size_t(6) * n * n * 4);
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x)
                for (int c = 0; c < 4; ++c) {
                    const float* t = m.face(f).at(x, y);
                    const double v = channels <= 2 ? (c < 3 ? t[0] : channels == 2 ? t[1] : 1.0)
                                                   : (c < 3 ? t[c] : channels == 4 ? t[3] : 1.0);
                    ref[0][((std::size_t(f) * n + y) * n + x) * 4 + c] = v;
                }
    for (int l = 1; l < levels; ++l) {
        const int fine = n >> (l - 1), m2 = fine / 2;
        ref[std::size_t(l)].resize(std::size_t(6) * m2 * m2 * 4);
        for (int f = 0; f < 6; ++f)
            for (int y = 0; y < m2; ++y)
                for (int x = 0; x < m2; ++x)
                    for (int c = 0; c < 4; ++c) {
                        double s = 0, w = 0;
                        for (int dy = 0; dy < 2; ++dy)
                            for (int dx = 0; dx < 2; ++dx) {
                                const double o = cube::Mapping::texelSolidAngle(Grid::Cell, fine, 2 * x + dx, 2 * y + dy);
                                s += o * ref[std::size_t(l - 1)][((std::size_t(f) * fine + 2 * y + dy) * fine + 2 * x + dx) * 4 + c];
                                w += o;
                            }
                        ref[std::size_t(l)][((std::size_t(f) * m2 + y) * m2 + x) * 4 + c] = s / w;
                    }
    }
    return ref;
}

}  // namespace

// Level 0 holds the faces as stored (half or float), each further level is the solid-angle
// weighted mean of its children (recomputed here in double from level 0), a constant map is
// constant at every level, and the header, index, descriptor and key/value data follow the
// specification.
TEST(Ktx2, CubeMapsWithMipChainsFollowTheSpecification) {
    TempDir dir;
    for (const bool useHalf : {true, false})
        for (const int channels : {1, 3, 4}) {
            SCOPED_TRACE(std::string(useHalf ? "half" : "float") + ", channels " + std::to_string(channels));
            const int n = 32;
            const EnvMap m = patternCube(n, channels);
            const std::string src = dir / "src.exr", out = dir / "cube.ktx2";
            writeEnvMap(m, src);
            const Result r = envmapRun("convert " + q(src) + " " + q(out) + " --to cube --size 32 --filter nearest --mips --json" +
                                           (useHalf ? "" : " --pixel-type float"),
                                       dir);
            ASSERT_EQ(r.code, 0) << r.err;
            const auto j = nlohmann::json::parse(r.out);
            EXPECT_EQ(j["output"]["pixel_type"], useHalf ? "half" : "float");
            EXPECT_EQ(j["output"]["mip_levels"], 6);
            const Ktx2 k = parse(out);
            EXPECT_EQ(k.vkFormat, useHalf ? 97u : 109u);
            EXPECT_EQ(k.typeSize, useHalf ? 2u : 4u);
            EXPECT_EQ(k.width, unsigned(n));
            EXPECT_EQ(k.height, unsigned(n));
            EXPECT_EQ(k.depth, 0u);
            EXPECT_EQ(k.layers, 0u);
            EXPECT_EQ(k.faces, 6u);
            ASSERT_EQ(k.levelCount, 6u);  // 32, 16, 8, 4, 2, 1
            const std::vector<std::vector<double>> ref = referenceChain(m, 6);
            double worst = 0;
            for (int l = 0; l < 6; ++l) {
                const int s = n >> l;
                for (int f = 0; f < 6; ++f)
                    for (int y = 0; y < s; ++y)
                        for (int x = 0; x < s; ++x)
                            for (int c = 0; c < 4; ++c) {
                                const double want = ref[std::size_t(l)][((std::size_t(f) * s + y) * s + x) * 4 + c];
                                const double got = k.texel(l, f, x, y, c);
                                worst = std::max(worst, std::abs(got - want) / std::max(1.0, std::abs(want)));
                            }
            }
            // Level 0 is the map itself; the means agree to the file's rounding.
            EXPECT_LT(worst, useHalf ? 4.9e-4 : 4e-7);
        }
    // The white furnace: a constant map is that constant at every level, exactly.
    EnvMap white(Format::Cube, 16, 3);
    for (float& v : white.storage().pixels()) v = 0.75f;
    WriteOptions o;
    o.mips = true;
    const std::string path = dir / "white.ktx2";
    writeEnvMap(white, path, o);
    const Ktx2 k = parse(path);
    ASSERT_EQ(k.levelCount, 5u);
    for (int l = 0; l < 5; ++l)
        for (int f = 0; f < 6; ++f)
            for (int y = 0; y < (16 >> l); ++y)
                for (int x = 0; x < (16 >> l); ++x) ASSERT_EQ(k.texel(l, f, x, y, 1), 0.75f) << "level " << l;
}

// Maps a KTX2 cube cannot hold and options without effect are usage errors, and nothing is written.
TEST(Ktx2, WhatAKtx2CubeCannotHoldIsRefused) {
    TempDir dir;
    const std::string sample = ENVMAP_SOURCE_DIR "/data/forest.exr", out = dir / "o.ktx2";
    for (const char* args : {"--to latlong --size 64", "--to cube --size 24 --mips", "--to cube --size 16 --layout vcross",
                                    "--to cube --size 16 --grid node"}) {
        const Result r = envmapRun("convert " + q(sample) + " " + q(out) + " " + std::string(args), dir);
        EXPECT_EQ(r.code, 2) << args << ": " << r.err;
        EXPECT_FALSE(fs::exists(out)) << args;
    }
    // Mip chains go to KTX2, DDS and single OpenEXR files: not to a PNG or one EXR per face.
    for (const std::string& other : {std::string(dir / "o.png"), std::string(dir / "o_%.exr")}) {
        const Result r = envmapRun("convert " + q(sample) + " " + q(other) + " --to cube --size 16 --mips", dir);
        EXPECT_EQ(r.code, 2) << other;
        EXPECT_NE(r.err.find("--mips"), std::string::npos) << r.err;
    }
}

// ktx-parse reads the same structure: format, faces, levels and their sizes, the descriptor,
// the orientation.
TEST(Ktx2, KtxParseReadsTheFiles) {
    const std::string reader = ENVMAP_SOURCE_DIR "/tests/ktx/read_ktx2.mjs";
    const bool installed = fs::exists(ENVMAP_SOURCE_DIR "/tests/ktx/node_modules/ktx-parse/package.json") &&
                           std::system("node --version > /dev/null 2>&1") == 0;
    if (!installed) {
        if (const char* req = std::getenv("ENVMAP_REQUIRE_KTX_PARSE"); req && std::string(req) == "1")
            FAIL() << "ktx-parse is not installed in tests/ktx (npm ci --prefix tests/ktx)";
        GTEST_SKIP() << "ktx-parse is not installed in tests/ktx (npm ci --prefix tests/ktx)";
    }
    TempDir dir;
    const std::string sample = ENVMAP_SOURCE_DIR "/data/forest.exr";
    for (const bool useHalf : {true, false}) {
        const std::string out = dir / "f.ktx2";
        ASSERT_EQ(envmapRun("convert " + q(sample) + " " + q(out) + " --to cube --size 64 --mips" +
                                (useHalf ? "" : " --pixel-type float"),
                            dir)
                      .code,
                  0);
        const Result r = test::runProgram("node", q(reader) + " " + q(out), dir);
        ASSERT_EQ(r.code, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j["vkFormat"], useHalf ? 97 : 109);
        EXPECT_EQ(j["typeSize"], useHalf ? 2 : 4);
        EXPECT_EQ(j["pixelWidth"], 64);
        EXPECT_EQ(j["pixelHeight"], 64);
        EXPECT_EQ(j["faceCount"], 6);
        EXPECT_EQ(j["layerCount"], 0);
        ASSERT_EQ(j["levelCount"], 7);
        for (int l = 0; l < 7; ++l) {
            const int s = 64 >> l;
            EXPECT_EQ(j["levels"][l]["bytes"], 6 * s * s * 4 * (useHalf ? 2 : 4)) << "level " << l;
        }
        const auto& d = j["dfd"][0];
        EXPECT_EQ(d["colorModel"], 1);
        EXPECT_EQ(d["transferFunction"], 1);
        ASSERT_EQ(d["samples"].size(), 4u);
        EXPECT_EQ(d["samples"][3]["channelType"], 15 | 0xC0);
        // ktx-parse keeps a string value with its terminating NUL as given.
        const std::string orientation = j["keyValue"]["KTXorientation"].is_string()
                                            ? j["keyValue"]["KTXorientation"].get<std::string>()
                                            : std::string();
        EXPECT_EQ(orientation.substr(0, 2), "rd") << r.out;
    }
    // The packed floats: ktx-parse finds their formats, 4-byte texels and descriptors.
    for (const auto& [type, vk, samples] : {std::tuple{"b10g11r11", 122, 3}, std::tuple{"e5b9g9r9", 123, 6}}) {
        SCOPED_TRACE(type);
        const std::string out = dir / "p.ktx2";
        ASSERT_EQ(envmapRun("convert " + q(sample) + " " + q(out) + " --to cube --size 32 --mips --pixel-type " + type, dir).code, 0);
        const Result r = test::runProgram("node", q(reader) + " " + q(out), dir);
        ASSERT_EQ(r.code, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j["vkFormat"], vk);
        EXPECT_EQ(j["typeSize"], 4);
        ASSERT_EQ(j["levelCount"], 6);
        for (int l = 0; l < 6; ++l) EXPECT_EQ(j["levels"][l]["bytes"], 6 * (32 >> l) * (32 >> l) * 4) << "level " << l;
        const auto& d = j["dfd"][0];
        EXPECT_EQ(d["bytesPlane"][0], 4);
        ASSERT_EQ(d["samples"].size(), std::size_t(samples));
        if (samples == 6) {
            EXPECT_EQ(d["samples"][1]["bitOffset"], 27);
            EXPECT_EQ(d["samples"][1]["channelType"], 0x20);
            EXPECT_EQ(d["samples"][1]["sampleLower"], 15);
        }
    }
}

// DDS (DX10 header) cube maps, read by the layout of Microsoft's DDS reference: magic, header
// and pixel-format sizes, the cube caps and the DX10 header's format, dimension, cube flag
// and array size; faces each followed by their mip chain, holding the texels of the KTX2
// file written from the same map (its levels were checked above). OpenImageIO 2.4's DDS
// reader takes none of the float formats ("Unsupported compression type"), so it cannot serve.
TEST(Dds, CubeMapsWithMipChainsHoldTheKtx2Texels) {
    TempDir dir;
    const std::string sample = ENVMAP_SOURCE_DIR "/data/forest.exr";
    for (const bool useHalf : {true, false}) {
        SCOPED_TRACE(useHalf ? "half" : "float");
        const std::string type = useHalf ? "" : " --pixel-type float";
        const std::string dds = dir / "c.dds", ktx = dir / "c.ktx2";
        for (const std::string& out : {dds, ktx})
            ASSERT_EQ(envmapRun("convert " + q(sample) + " " + q(out) + " --to cube --size 32 --mips" + type, dir).code, 0);
        const Ktx2 k = parse(ktx);
        const std::vector<unsigned char> b = readBytes(dds);
        ASSERT_GE(b.size(), 148u);
        EXPECT_EQ(u32(b, 0), 0x20534444u);  // "DDS "
        EXPECT_EQ(u32(b, 4), 124u);         // dwSize
        EXPECT_EQ(u32(b, 8) & 0x1007u, 0x1007u);  // caps, height, width, pixel format
        EXPECT_NE(u32(b, 8) & 0x20000u, 0u);      // mip-map count
        EXPECT_EQ(u32(b, 12), 32u);               // height
        EXPECT_EQ(u32(b, 16), 32u);               // width
        EXPECT_EQ(u32(b, 28), 6u);                // dwMipMapCount
        EXPECT_EQ(u32(b, 76), 32u);               // DDS_PIXELFORMAT.dwSize
        EXPECT_EQ(u32(b, 80), 0x4u);              // DDPF_FOURCC
        EXPECT_EQ(u32(b, 84), 0x30315844u);       // "DX10"
        EXPECT_EQ(u32(b, 108) & 0x401008u, 0x401008u);  // texture, complex, mip-map
        EXPECT_EQ(u32(b, 112), 0xFE00u);          // cube map, all six faces
        EXPECT_EQ(u32(b, 128), useHalf ? 10u : 2u);  // DXGI_FORMAT_R16G16B16A16_FLOAT / R32G32B32A32_FLOAT
        EXPECT_EQ(u32(b, 132), 3u);               // TEXTURE2D
        EXPECT_EQ(u32(b, 136), 0x4u);             // TEXTURECUBE
        EXPECT_EQ(u32(b, 140), 1u);               // one cube
        const std::size_t texel = useHalf ? 8 : 16;
        std::size_t at = 148, chainBytes = 0;
        for (int l = 0; l < 6; ++l) chainBytes += std::size_t(32 >> l) * std::size_t(32 >> l) * texel;
        ASSERT_EQ(b.size(), at + 6 * chainBytes);
        for (int f = 0; f < 6; ++f)
            for (int l = 0; l < 6; ++l) {
                const int s = 32 >> l;
                for (int y = 0; y < s; ++y)
                    for (int x = 0; x < s; ++x, at += texel)
                        for (int c = 0; c < 4; ++c) {
                            const std::size_t ki = k.levels[std::size_t(l)].offset +
                                                   (((std::size_t(f) * s + y) * s + x) * 4 + c) * k.typeSize;
                            ASSERT_EQ(0, std::memcmp(&b[at + std::size_t(c) * k.typeSize], &k.bytes[ki], k.typeSize))
                                << "face " << f << " level " << l << " texel " << x << "," << y;
                        }
            }
    }
}

// The packed floats: B10G11R11_UFLOAT_PACK32 and E5B9G9R9_UFLOAT_PACK32 in KTX2 (their typeSize
// 4, their descriptors), every level within the format's rounding of the solid-angle mean of
// its children, the rounding error reported, and alpha and negatives left out and counted.
TEST(Ktx2, PackedFloatsHoldEveryLevelToTheirRounding) {
    TempDir dir;
    const int n = 16;
    EnvMap m = patternCube(n, 4);
    m.face(2).at(3, 4)[0] = -1.0f;  // a negative channel, written as 0
    const std::string src = dir / "src.exr";
    writeEnvMap(m, src);
    // Each channel's error against the texel's brightest: at most half a step of the format's
    // mantissa (6 bits for R and G, 5 for B of B10G11R11: 2^-6 for B; 9 bits under E5B9G9R9's
    // shared exponent, whose brightest mantissa is at least 256: 2^-9).
    const struct {
        const char* name;
        unsigned vk;
        double bound;
    } cases[] = {{"b10g11r11", 122, std::ldexp(1.0, -6)}, {"e5b9g9r9", 123, std::ldexp(1.0, -9)}};
    for (const auto& c : cases) {
        SCOPED_TRACE(c.name);
        const std::string out = dir / (std::string(c.name) + ".ktx2");
        const Result r = envmapRun("convert " + q(src) + " " + q(out) + " --to cube --size 16 --filter nearest --mips --json " +
                                       "--pixel-type " + c.name,
                                   dir);
        ASSERT_EQ(r.code, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j["output"]["pixel_type"], c.name);
        EXPECT_EQ(j["negative_zeroed"], 1);
        EXPECT_EQ(j["clamped_packed"], 0);
        EXPECT_GT(j["packed_max_rel_error"].get<double>(), 0.0);
        EXPECT_LE(j["packed_max_rel_error"].get<double>(), c.bound);
        EXPECT_NE(r.err.find("alpha was left out"), std::string::npos) << r.err;
        const Ktx2 k = parse(out);
        EXPECT_EQ(k.vkFormat, c.vk);
        EXPECT_EQ(k.typeSize, 4u);
        ASSERT_EQ(k.levelCount, 5u);
        const auto ref = referenceChain(m, 5);
        double worst = 0;
        for (int l = 0; l < 5; ++l) {
            const int s = n >> l;
            for (int f = 0; f < 6; ++f)
                for (int y = 0; y < s; ++y)
                    for (int x = 0; x < s; ++x) {
                        const double* mean = &ref[std::size_t(l)][((std::size_t(f) * s + y) * s + x) * 4];
                        const double top = std::max({mean[0], mean[1], mean[2]});
                        for (int ch = 0; ch < 3; ++ch) {
                            const double want = std::max(mean[ch], 0.0);  // negatives are written as 0
                            worst = std::max(worst, std::abs(k.texel(l, f, x, y, ch) - want) / std::max(top, 1e-3));
                        }
                    }
        }
        EXPECT_LE(worst, c.bound);
        EXPECT_GT(worst, c.bound / 64);  // it did round: the check sees the format
    }
}

// What a KTX2 or DDS file holds reads back: the cube map of level 0 texel for texel (float
// exactly, half and the packed floats as their codes decode), tagged cube by the container,
// with `info` naming the container and the texel type.
TEST(Containers, ReadBackAsTheCubeMapTheyHold) {
    TempDir dir;
    const int n = 16;
    const EnvMap m = patternCube(n, 3);
    const std::string src = dir / "src.exr";
    writeEnvMap(m, src);
    for (const char* type : {"float", "half", "b10g11r11", "e5b9g9r9"})
        for (const char* ext : {".ktx2", ".dds"}) {
            SCOPED_TRACE(std::string(type) + ext);
            const std::string out = dir / (std::string("c") + ext), back = dir / "back.exr";
            ASSERT_EQ(envmapRun("convert " + q(src) + " " + q(out) + " --to cube --size 16 --filter nearest --mips --pixel-type " +
                                    type,
                                dir)
                          .code,
                      0);
            const Result info = envmapRun("info " + q(out) + " --json", dir);
            ASSERT_EQ(info.code, 0) << info.err;
            const auto ji = nlohmann::json::parse(info.out);
            EXPECT_EQ(ji["file_format"], std::string(ext).substr(1)) << info.out;
            EXPECT_EQ(ji["pixel_type"], type) << info.out;
            const Result r = envmapRun("convert " + q(out) + " " + q(back) + " --to cube --grid cell --layout vstrip "
                                       "--pixel-type float --json",
                                       dir);
            ASSERT_EQ(r.code, 0) << r.err;
            const auto j = nlohmann::json::parse(r.out);
            EXPECT_EQ(j["input"]["format"], "cube");
            EXPECT_EQ(j["input"]["size"], n);
            EXPECT_EQ(j["copied"], true) << "same format, size and grid: a copy";
            const EnvMap got = readEnvMap(back);
            ASSERT_EQ(got.faceWidth(), n);
            // The KTX2 file of the same type holds the reference codes (its texels were checked
            // against the specification above).
            const std::string ktx = dir / "ref.ktx2";
            ASSERT_EQ(envmapRun("convert " + q(src) + " " + q(ktx) + " --to cube --size 16 --filter nearest --pixel-type " + type, dir)
                          .code,
                      0);
            const Ktx2 k = parse(ktx);
            for (int f = 0; f < 6; ++f)
                for (int y = 0; y < n; ++y)
                    for (int x = 0; x < n; ++x)
                        for (int c = 0; c < 3; ++c)
                            ASSERT_EQ(got.face(f).at(x, y)[c], k.texel(0, f, x, y, c)) << f << " " << x << "," << y;
        }
}

namespace {

void le32(std::vector<unsigned char>& b, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<unsigned char>((v >> (8 * i)) & 0xff));
}

// A 2D KTX2 texture of R32G32B32_SFLOAT written here by the specification (what other tools
// write for a lat-long), texel (x, y) = (x, y, 7), its rows going down ("rd") or up ("ru").
std::vector<unsigned char> ktx2LatLong(int w, int h, const char* orientation) {
    std::vector<unsigned char> b = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};
    for (std::uint32_t v : {106u, 4u, std::uint32_t(w), std::uint32_t(h), 0u, 0u, 1u, 1u, 0u}) le32(b, v);
    const std::string kv = std::string("KTXorientation") + '\0' + orientation + '\0';
    const std::uint32_t dfdLen = 4 + 24 + 16 * 3, kvd = 80 + 24 + dfdLen, kvLen = 4 + std::uint32_t((kv.size() + 3) / 4 * 4);
    const std::uint32_t data = (kvd + kvLen + 15) / 16 * 16, bytes = std::uint32_t(w * h * 12);
    for (std::uint32_t v : {80u + 24u, dfdLen, kvd, kvLen}) le32(b, v);
    for (int i = 0; i < 4; ++i) le32(b, 0);  // sgd offset, length
    for (std::uint32_t v : {data, 0u, bytes, 0u, bytes, 0u}) le32(b, v);
    le32(b, dfdLen);
    le32(b, 0);
    le32(b, 2u | ((24u + 16u * 3u) << 16));
    b.insert(b.end(), {1, 1, 1, 0});
    le32(b, 0);
    b.insert(b.end(), {12, 0, 0, 0, 0, 0, 0, 0});
    for (unsigned c = 0; c < 3; ++c) {
        b.insert(b.end(), {static_cast<unsigned char>(c * 32), 0, 31, static_cast<unsigned char>(c | 0xC0)});
        le32(b, 0), le32(b, 0xBF800000u), le32(b, 0x3F800000u);
    }
    le32(b, std::uint32_t(kv.size()));
    b.insert(b.end(), kv.begin(), kv.end());
    while (b.size() < data) b.push_back(0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (float v : {float(x), float(y), 7.0f}) {
                std::uint32_t bits;
                std::memcpy(&bits, &v, 4);
                le32(b, bits);
            }
    return b;
}

void writeBytes(const std::string& path, const std::vector<unsigned char>& b) {
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

}  // namespace

// Files of other writers: a 2D KTX2 lat-long of three float channels (rows down or up), a DDS
// with a legacy FourCC (D3DFMT_A16B16G16R16F, no DX10 header). Broken ones are input errors
// that say what is wrong, and the existing output stays.
TEST(Containers, OtherWritersFilesAndBrokenOnes) {
    TempDir dir;
    for (const char* orientation : {"rd", "ru"}) {
        SCOPED_TRACE(orientation);
        const std::string in = dir / "ll.ktx2", out = dir / "ll.exr";
        writeBytes(in, ktx2LatLong(8, 4, orientation));
        const Result r = envmapRun("convert " + q(in) + " " + q(out) + " --from latlong --to latlong --size 8 --grid cell", dir);
        ASSERT_EQ(r.code, 0) << r.err;
        const Image img = readImage(out);
        ASSERT_EQ(img.width(), 8);
        ASSERT_EQ(img.height(), 4);
        const bool up = std::string(orientation) == "ru";
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 8; ++x) {
                EXPECT_EQ(img.at(x, y)[0], float(x));
                EXPECT_EQ(img.at(x, y)[1], float(up ? 3 - y : y));
                EXPECT_EQ(img.at(x, y)[2], 7.0f);
            }
    }
    {
        std::vector<unsigned char> b;
        le32(b, 0x20534444u);
        le32(b, 124);
        le32(b, 0x1007);
        le32(b, 2), le32(b, 4);  // height 2, width 4
        le32(b, 4 * 8), le32(b, 0), le32(b, 1);
        for (int i = 0; i < 11; ++i) le32(b, 0);
        le32(b, 32), le32(b, 0x4), le32(b, 113);
        for (int i = 0; i < 5; ++i) le32(b, 0);
        le32(b, 0x1000);
        for (int i = 0; i < 4; ++i) le32(b, 0);
        for (int t = 0; t < 8; ++t)
            for (float v : {0.5f * float(t), 2.0f, -1.0f, 1.0f}) {
                const std::uint16_t h = half(v).bits();
                b.push_back(static_cast<unsigned char>(h & 0xff));
                b.push_back(static_cast<unsigned char>(h >> 8));
            }
        const std::string in = dir / "legacy.dds";
        writeBytes(in, b);
        const Image img = readImage(in);
        ASSERT_EQ(img.width(), 4);
        ASSERT_EQ(img.height(), 2);
        ASSERT_EQ(img.channels(), 4);
        for (int t = 0; t < 8; ++t) {
            EXPECT_EQ(img.at(t % 4, t / 4)[0], 0.5f * float(t));
            EXPECT_EQ(img.at(t % 4, t / 4)[2], -1.0f);
        }
    }
    // Broken files: truncated inside level 0, an unknown texel format, a compressed file; each
    // an input error (exit 3) naming the file and the problem, the existing output untouched.
    const std::string good = dir / "good.ktx2", keep = dir / "keep.exr";
    ASSERT_EQ(envmapRun("convert " + q(ENVMAP_SOURCE_DIR "/data/forest.exr") + " " + q(good) + " --from latlong --to cube --size 16", dir)
                  .code,
              0);
    ASSERT_EQ(envmapRun("convert " + q(good) + " " + q(keep) + " --to latlong --size 32", dir).code, 0);
    const std::string before = [&] {
        std::ifstream in(keep, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }();
    std::vector<unsigned char> bytes = readBytes(good);
    struct Broken {
        std::string name, expect;
        std::vector<unsigned char> bytes;
    };
    std::vector<Broken> broken;
    broken.push_back({"truncated.ktx2", "truncated", {bytes.begin(), bytes.begin() + std::ptrdiff_t(bytes.size() - 100)}});
    std::vector<unsigned char> fmt = bytes;
    fmt[12] = 37;  // VK_FORMAT_R8G8B8A8_UNORM
    broken.push_back({"format.ktx2", "VkFormat 37", fmt});
    std::vector<unsigned char> zstd = bytes;
    zstd[44] = 2;  // Zstandard
    broken.push_back({"zstd.ktx2", "supercompression", zstd});
    std::vector<unsigned char> header(bytes.begin(), bytes.begin() + 60);
    broken.push_back({"header.ktx2", "not a readable KTX2", header});
    for (const Broken& b : broken) {
        SCOPED_TRACE(b.name);
        writeBytes(dir / b.name, b.bytes);
        const Result r = envmapRun("convert " + q(dir / b.name) + " " + q(keep) + " --to latlong --size 32", dir);
        EXPECT_EQ(r.code, 3) << r.err;
        EXPECT_NE(r.err.find(b.name), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(b.expect), std::string::npos) << r.err;
        std::ifstream in(keep, std::ios::binary);
        EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()), before);
    }
}
