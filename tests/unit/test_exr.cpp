// OpenEXR through OpenEXR (src/io/exr.cpp): round trips in half and float, scanline, tiled,
// mip-mapped and multi-part inputs made with OpenEXR's API, the header and pixels OpenImageIO
// gives for the same files (read through the OpenImageIO module, src/oiio/api.h), the writer's
// files read back by OpenImageIO bit for bit and described by exrheader as OpenImageIO's own
// writer describes them, and a PNG read through the module.
#include "io/io_internal.h"
#include "oiio/api.h"
#include "support/cli_run.h"

#include <envmap/error.h>
#include <envmap/io.h>
#include <envmap/layout.h>

#include <ImfChannelList.h>
#include <ImfEnvmapAttribute.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfTiledOutputFile.h>
#include <Imath/half.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

using namespace envmap;
using test::TempDir;

namespace {

// Values every half holds exactly, distinct per texel and channel.
float value(int x, int y, int c, int level = 0) { return float((x * 7 + y * 13 + c * 5) % 97) / 8.0f - 4.0f + 100.0f * float(level); }

Image pattern(int w, int h, int channels) {
    Image img(w, h, channels);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < channels; ++c) img.at(x, y)[c] = value(x, y, c);
    return img;
}

bool sameBits(const Image& a, const Image& b) {
    return a.width() == b.width() && a.height() == b.height() && a.channels() == b.channels() &&
           std::memcmp(a.data(), b.data(), a.pixelCount() * std::size_t(a.channels()) * sizeof(float)) == 0;
}

// The file as OpenImageIO reads it: header, and every channel as float.
struct OiioRead {
    oiio::Header header;
    std::vector<float> pixels;
};
OiioRead readWithOiio(const std::string& path) {
    OiioRead r;
    bool opened = false;
    std::string error;
    const bool ok = oiio::module("the test").read(
        path, r.header,
        [&](const oiio::Header& h, int& channels) {
            channels = int(h.channelNames.size());
            r.pixels.assign(std::size_t(h.width) * std::size_t(h.height) * std::size_t(channels), 0.0f);
            return r.pixels.data();
        },
        opened, error);
    EXPECT_TRUE(ok) << path << ": " << error;
    return r;
}

// The header as exr.cpp reads it.
oiio::Header readWithExr(const std::string& path) {
    oiio::Header h;
    bool opened = false;
    std::string error;
    EXPECT_TRUE(io::readExr(path, h, [](const oiio::Header&, int&) -> float* { return nullptr; }, 0, opened, error))
        << path << ": " << error;
    return h;
}

// A scanline file of `names` channels (one type, or `types` per channel) over a data window
// starting at (x0, y0): channel k of texel (x, y) is value(x, y, k).
void writeScanline(const std::string& path, const std::vector<std::string>& names, Imf::PixelType type, int w, int h,
                   int x0 = 0, int y0 = 0, std::vector<Imf::PixelType> types = {}) {
    if (types.empty()) types.assign(names.size(), type);
    Imf::Header header(Imath::Box2i({0, 0}, {x0 + w - 1, y0 + h - 1}), Imath::Box2i({x0, y0}, {x0 + w - 1, y0 + h - 1}));
    std::vector<std::vector<float>> f(names.size());
    std::vector<std::vector<half>> hv(names.size());
    std::vector<std::vector<unsigned>> u(names.size());
    Imf::FrameBuffer fb;
    for (std::size_t k = 0; k < names.size(); ++k) {
        header.channels().insert(names[k], Imf::Channel(types[k]));
        f[k].resize(std::size_t(w) * std::size_t(h));
        hv[k].resize(f[k].size());
        u[k].resize(f[k].size());
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
                f[k][i] = value(x, y, int(k));
                hv[k][i] = half(f[k][i]);
                u[k][i] = unsigned(x * 1000003 + y * 7919 + int(k));
            }
        const std::ptrdiff_t shift = -std::ptrdiff_t(x0) - std::ptrdiff_t(y0) * w;
        if (types[k] == Imf::FLOAT)
            fb.insert(names[k], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(f[k].data() + shift), sizeof(float),
                                           sizeof(float) * std::size_t(w)));
        else if (types[k] == Imf::HALF)
            fb.insert(names[k], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(hv[k].data() + shift), sizeof(half),
                                           sizeof(half) * std::size_t(w)));
        else
            fb.insert(names[k], Imf::Slice(Imf::UINT, reinterpret_cast<char*>(u[k].data() + shift), sizeof(unsigned),
                                           sizeof(unsigned) * std::size_t(w)));
    }
    Imf::OutputFile out(path.c_str(), header);
    out.setFrameBuffer(fb);
    out.writePixels(h);
}

// A tiled RGB half file; level (lx, ly) of a mip- or rip-map holds value(x, y, c, lx + ly).
void writeTiled(const std::string& path, int w, int h, Imf::LevelMode mode) {
    Imf::Header header(w, h);
    for (const char* n : {"R", "G", "B"}) header.channels().insert(n, Imf::Channel(Imf::HALF));
    header.setTileDescription(Imf::TileDescription(8, 8, mode));
    Imf::TiledOutputFile out(path.c_str(), header);
    for (int ly = 0; ly < out.numYLevels(); ++ly)
        for (int lx = 0; lx < out.numXLevels(); ++lx) {
            if (mode != Imf::RIPMAP_LEVELS && lx != ly) continue;
            const int lw = out.levelWidth(lx), lh = out.levelHeight(ly);
            std::vector<half> px(std::size_t(lw) * std::size_t(lh) * 3);
            for (int y = 0; y < lh; ++y)
                for (int x = 0; x < lw; ++x)
                    for (int c = 0; c < 3; ++c)
                        px[(std::size_t(y) * std::size_t(lw) + std::size_t(x)) * 3 + std::size_t(c)] = half(value(x, y, c, lx + ly));
            Imf::FrameBuffer fb;
            for (int c = 0; c < 3; ++c)
                fb.insert(std::string(1, "RGB"[c]), Imf::Slice(Imf::HALF, reinterpret_cast<char*>(px.data() + c),
                                                              3 * sizeof(half), 3 * sizeof(half) * std::size_t(lw)));
            out.setFrameBuffer(fb);
            out.writeTiles(0, out.numXTiles(lx) - 1, 0, out.numYTiles(ly) - 1, lx, ly);
        }
}

// Runs exrheader on `path`: its lines but the file name and the capture date.
std::string exrheaderOf(const std::string& path) {
    std::FILE* p = ::popen(("exrheader '" + path + "' 2>&1").c_str(), "r");
    if (!p) return "";
    std::string text, line;
    char buf[512];
    while (std::fgets(buf, sizeof buf, p)) text += buf;
    ::pclose(p);
    std::istringstream in(text);
    std::string kept;
    while (std::getline(in, line))
        if (line.find(path) == std::string::npos && line.rfind("capDate", 0) != 0) kept += line + "\n";
    return kept;
}

}  // namespace

TEST(Exr, HalfAndFloatRoundTripBitExactlyForAnyThreadCount) {
    TempDir dir;
    for (const bool half : {false, true})
        for (int channels = 1; channels <= 4; ++channels) {
            const Image img = pattern(37, 19, channels);
            const std::string path = dir / ("rt" + std::to_string(channels) + (half ? "h" : "f") + ".exr");
            WriteOptions wo;
            wo.half = half;
            wo.threads = 3;
            writeImage(img, path, wo);
            FileInfo fi;
            const Image back = readImage(path, "", &fi);
            EXPECT_TRUE(sameBits(img, back)) << path;
            EXPECT_EQ(fi.fileFormat, "openexr");
            EXPECT_EQ(fi.pixelType, half ? "half" : "float");
            EXPECT_EQ(fi.channels, channels);
            EXPECT_EQ(fi.colorspace, "lin_rec709");
            // One thread or several: the same file content and the same pixels.
            wo.threads = 1;
            writeImage(img, path + ".1.exr", wo);
            EXPECT_TRUE(sameBits(readImage(path + ".1.exr"), back)) << path;
        }
}

TEST(Exr, WrittenFilesReadBackIdenticallyWithOpenImageIO) {
    TempDir dir;
    const EnvMap cube(Format::Cube, 8, 3, Grid::Node);
    EnvMap m = cube;
    for (std::size_t i = 0; i < m.storage().pixelCount() * 3; ++i) m.storage().data()[i] = float(i % 251) * 0.37f - 9.0f;
    for (const bool half : {false, true}) {
        const std::string path = dir / (half ? "cube_h.exr" : "cube_f.exr");
        WriteOptions wo;
        wo.half = half;
        writeEnvMap(m, path, wo);
        FileInfo fi;
        const Image ours = readImage(path, "", &fi);
        const OiioRead theirs = readWithOiio(path);
        ASSERT_EQ(theirs.pixels.size(), ours.pixelCount() * 3);
        EXPECT_EQ(std::memcmp(theirs.pixels.data(), ours.data(), theirs.pixels.size() * sizeof(float)), 0) << path;
        EXPECT_EQ(theirs.header.fileFormat, fi.fileFormat);
        EXPECT_EQ(theirs.header.pixelType, fi.pixelType);
        EXPECT_EQ(theirs.header.get("envmap:layout"), "exr");
        EXPECT_EQ(fi.exrEnvmap, "cube");
        const EnvMap back = readEnvMap(path);
        EXPECT_EQ(back.format(), Format::Cube);
        EXPECT_EQ(back.grid(), Grid::Node);
    }
}

TEST(Exr, ExrheaderShowsWhatOpenImageIOsWriterWrote) {
    if (std::system("exrheader > /dev/null 2>&1") == 127) GTEST_SKIP() << "exrheader (openexr-tools) is not installed";
    TempDir dir;
    for (const Format f : {Format::Cube, Format::LatLong})
        for (const bool half : {false, true}) {
            EnvMap m(f, 8, 3, Grid::Node);
            const std::string ours = dir / "ours.exr", theirs = dir / "theirs.exr";
            WriteOptions wo;
            wo.half = half;
            writeEnvMap(m, ours, wo);
            // The same image and string attributes through OpenImageIO's writer, as written before.
            const Image img = readImage(ours);
            oiio::WriteRequest r;
            r.width = img.width();
            r.height = img.height();
            r.channels = 3;
            r.type = half ? oiio::PixelType::Half : oiio::PixelType::Float;
            r.pixels = img.data();
            for (const auto& [k, v] : readWithExr(ours).strings)
                if (k != "type" && k != "capDate") r.attributes.emplace_back(k, v);
            r.attributes.emplace_back("compression", "zip");
            std::string error;
            ASSERT_EQ(oiio::module("the test").write(theirs, r, error), oiio::WriteStage::Done) << error;
            const std::string a = exrheaderOf(ours), b = exrheaderOf(theirs);
            EXPECT_EQ(a, b);
            EXPECT_NE(a.find("compression (type compression): zip"), std::string::npos) << a;
            EXPECT_NE(a.find("envmap (type envmap)"), std::string::npos) << a;
        }
}

TEST(Exr, TiledMipMappedAndMultiPartInputsGiveLevelZeroOfTheFirstPart) {
    TempDir dir;
    const Image expected = [] {
        Image img(20, 12, 3);
        for (int y = 0; y < 12; ++y)
            for (int x = 0; x < 20; ++x)
                for (int c = 0; c < 3; ++c) img.at(x, y)[c] = value(x, y, c);
        return img;
    }();
    for (const Imf::LevelMode mode : {Imf::ONE_LEVEL, Imf::MIPMAP_LEVELS, Imf::RIPMAP_LEVELS}) {
        const std::string path = dir / ("tiled" + std::to_string(int(mode)) + ".exr");
        writeTiled(path, 20, 12, mode);
        FileInfo fi;
        EXPECT_TRUE(sameBits(readImage(path, "", &fi), expected)) << path;
        EXPECT_EQ(fi.pixelType, "half");
        const OiioRead theirs = readWithOiio(path);
        EXPECT_EQ(std::memcmp(theirs.pixels.data(), expected.data(), theirs.pixels.size() * sizeof(float)), 0) << path;
    }

    // Two parts: the first is read, as OpenImageIO's subimage 0.
    const std::string path = dir / "parts.exr";
    {
        std::vector<Imf::Header> headers(2, Imf::Header(20, 12));
        for (int p = 0; p < 2; ++p) {
            headers[std::size_t(p)].setName(p == 0 ? "first" : "second");
            headers[std::size_t(p)].setType(Imf::SCANLINEIMAGE);
            for (const char* n : {"R", "G", "B"}) headers[std::size_t(p)].channels().insert(n, Imf::Channel(Imf::FLOAT));
        }
        Imf::MultiPartOutputFile out(path.c_str(), headers.data(), 2);
        for (int p = 0; p < 2; ++p) {
            Image img = expected;
            if (p == 1)
                for (std::size_t i = 0; i < img.pixelCount() * 3; ++i) img.data()[i] += 1000.0f;
            Imf::OutputPart part(out, p);
            Imf::FrameBuffer fb;
            for (int c = 0; c < 3; ++c)
                fb.insert(std::string(1, "RGB"[c]), Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(img.data() + c),
                                                              3 * sizeof(float), 3 * sizeof(float) * 20));
            part.setFrameBuffer(fb);
            part.writePixels(12);
        }
    }
    EXPECT_TRUE(sameBits(readImage(path), expected));
    const OiioRead theirs = readWithOiio(path);
    EXPECT_EQ(std::memcmp(theirs.pixels.data(), expected.data(), theirs.pixels.size() * sizeof(float)), 0);
}

// Channel order, pixel type and values as OpenImageIO reads the same file; the size is the
// display window (OpenImageIO's full size), the data window's pixels placed inside it.
TEST(Exr, ChannelsTypesAndWindowsMatchOpenImageIO) {
    TempDir dir;
    struct Case {
        std::vector<std::string> names;
        Imf::PixelType type;
        std::vector<Imf::PixelType> types;
        int x0, y0;
        bool refused = false;  // X,Y,Z is CIE XYZ; channels only in several layers
    };
    const std::vector<Case> cases = {
        {{"R", "G", "B"}, Imf::HALF, {}, 0, 0},
        {{"A", "B", "G", "R"}, Imf::FLOAT, {}, 0, 0},
        {{"Y"}, Imf::HALF, {}, 0, 0},
        {{"Y", "A"}, Imf::FLOAT, {}, 0, 0},
        {{"R", "G", "B", "A", "Z"}, Imf::FLOAT, {}, 0, 0},
        {{"P.x", "P.y", "P.z", "N.x", "N.y"}, Imf::FLOAT, {}, 0, 0, true},
        {{"X", "Y", "Z"}, Imf::FLOAT, {}, 0, 0, true},
        {{"diffuse.R", "diffuse.G", "diffuse.B", "R", "G", "B"}, Imf::HALF, {}, 0, 0},
        {{"R", "G", "B"}, Imf::HALF, {Imf::HALF, Imf::FLOAT, Imf::HALF}, 0, 0},
        {{"R"}, Imf::UINT, {}, 0, 0},
        {{"R", "G", "B"}, Imf::FLOAT, {}, 5, 3},
        {{"R", "G", "B", "A"}, Imf::UINT, {}, 2, 4},
    };
    int n = 0;
    for (const Case& c : cases) {
        const std::string path = dir / ("case" + std::to_string(n++) + ".exr");
        const int w = 11, h = 6;
        writeScanline(path, c.names, c.type, w, h, c.x0, c.y0, c.types);
        const oiio::Header ours = readWithExr(path);
        const OiioRead theirs = readWithOiio(path);
        EXPECT_EQ(ours.channelNames, theirs.header.channelNames) << path;
        EXPECT_EQ(ours.pixelType, theirs.header.pixelType) << path;
        EXPECT_EQ(ours.integer, theirs.header.integer) << path;
        EXPECT_EQ(theirs.header.width, w) << path;  // OpenImageIO's size is the data window's
        EXPECT_EQ(ours.width, c.x0 + w) << path;    // ours the display window's
        EXPECT_EQ(ours.height, c.y0 + h) << path;
        if (c.refused) {
            EXPECT_THROW((void)readImage(path, "raw"), Error) << path;
            continue;
        }
        FileInfo fi;
        const Image img = readImage(path, "raw", &fi);
        ASSERT_EQ(img.width(), c.x0 + w) << path;
        ASSERT_EQ(img.height(), c.y0 + h) << path;
        const std::size_t all = theirs.header.channelNames.size();
        bool same = true;
        for (int y = 0; y < img.height(); ++y)
            for (int x = 0; x < img.width(); ++x)
                for (int k = 0; k < img.channels(); ++k) {
                    const bool stored = x >= c.x0 && y >= c.y0;
                    const std::size_t i = std::size_t(y - c.y0) * std::size_t(w) + std::size_t(x - c.x0);
                    same &= img.at(x, y)[k] == (stored ? theirs.pixels[i * all + std::size_t(k)] : 0.0f);
                }
        EXPECT_TRUE(same) << path;
        EXPECT_EQ(fi.warnings.empty(), c.x0 == 0 && c.names.size() == std::size_t(img.channels())) << path;
    }
}

TEST(Exr, PngGoesThroughTheOpenImageIOModule) {
    TempDir dir;
    Image img(9, 5, 3);
    for (std::size_t i = 0; i < img.pixelCount() * 3; ++i) img.data()[i] = float(i % 17) / 16.0f;
    writeImage(img, dir / "a.png");
    FileInfo fi;
    const Image back = readImage(dir / "a.png", "", &fi);
    EXPECT_EQ(fi.fileFormat, "png");
    EXPECT_EQ(fi.pixelType, "uint8");
    ASSERT_EQ(back.channels(), 3);
    for (std::size_t i = 0; i < img.pixelCount() * 3; ++i) EXPECT_NEAR(back.data()[i], img.data()[i], 5e-3f);
}

// Maps whose layout keeps every row in one face (single, vstrip, OpenEXR's cube, its faces
// mirrored) are written from the faces' own rows, a block of rows at a time, without a packed
// copy: the file holds packLayout's pixels exactly (float) or their halves (half, values beyond
// 65504 clamped), for one and for several blocks (OpenEXR threads 1 and 3) and every
// channel count; the crosses, packed first, agree too.
TEST(Exr, LayoutsWrittenByRowsHoldThePackedPixels) {
    TempDir dir;
    for (int channels : {1, 3, 4})
        for (Layout layout : {Layout::ExrCube, Layout::VStrip, Layout::HCross, Layout::Single})
            for (bool useHalf : {false, true})
                for (int threads : {1, 3}) {
                    const Format f = layout == Layout::Single ? Format::LatLong : Format::Cube;
                    EnvMap m(f, f == Format::Cube ? 70 : 280, channels, layout == Layout::ExrCube ? Grid::Node : Grid::Cell);
                    auto& px = m.storage().pixels();
                    for (std::size_t i = 0; i < px.size(); ++i) px[i] = float(i % 9973) * 0.37f - 900.0f;
                    px[5] = 1e6f;  // beyond half's range
                    WriteOptions o;
                    o.layout = layout;
                    o.half = useHalf;
                    o.threads = threads;
                    const std::string path = dir / "rows.exr";
                    const WriteReport rep = writeEnvMap(m, path, o);
                    EXPECT_EQ(rep.clampedHalf, useHalf ? 1 : 0);
                    const Image packed = packLayout(m, layout), back = readImage(path);
                    ASSERT_EQ(back.width(), packed.width());
                    ASSERT_EQ(back.height(), packed.height());
                    ASSERT_EQ(back.channels(), packed.channels());
                    for (std::size_t i = 0; i < packed.pixels().size(); ++i) {
                        const float v = packed.pixels()[i];
                        const float want = useHalf ? float(half(std::min(v, 65504.0f))) : v;
                        ASSERT_EQ(back.pixels()[i], want) << toString(layout) << " channels " << channels << " half "
                                                          << useHalf << " threads " << threads << " at " << i;
                    }
                }
}

// The warnings of a read, as one string.
std::string warningsOf(const FileInfo& fi) {
    std::string all;
    for (const std::string& w : fi.warnings) all += w + "\n";
    return all;
}

// OpenEXR's channels are named: a 4th channel that is not alpha is not read as alpha (R,G,B,Z
// used Z as alpha, X,Y,Z,W was taken as RGBA), R,G is red and green (it was read as grey and
// alpha), and what is filled in or left out is a warning naming the channels.
TEST(Exr, ChannelsAreTakenByTheirOpenExrNames) {
    TempDir dir;
    FileInfo fi;
    writeScanline(dir / "rgbz.exr", {"R", "G", "B", "Z"}, Imf::FLOAT, 8, 4);
    Image img = readImage(dir / "rgbz.exr", "", &fi);
    EXPECT_EQ(img.channels(), 3);
    EXPECT_EQ(img.at(3, 2)[2], value(3, 2, 2));
    ASSERT_EQ(fi.warnings.size(), 1u);
    EXPECT_NE(warningsOf(fi).find("left out Z"), std::string::npos) << warningsOf(fi);

    writeScanline(dir / "rgba.exr", {"R", "G", "B", "A"}, Imf::FLOAT, 8, 4);
    EXPECT_EQ(readImage(dir / "rgba.exr", "", &fi).channels(), 4);
    EXPECT_TRUE(fi.warnings.empty()) << warningsOf(fi);

    // R, G: red and green, blue 0.
    writeScanline(dir / "rg.exr", {"R", "G"}, Imf::FLOAT, 8, 4);
    img = readImage(dir / "rg.exr", "", &fi);
    ASSERT_EQ(img.channels(), 3);
    EXPECT_EQ(img.at(5, 1)[0], value(5, 1, 0));
    EXPECT_EQ(img.at(5, 1)[1], value(5, 1, 1));
    EXPECT_EQ(img.at(5, 1)[2], 0.0f);
    EXPECT_NE(warningsOf(fi).find("no B channel"), std::string::npos) << warningsOf(fi);

    // R, G, A: blue 0, alpha kept as the 4th.
    writeScanline(dir / "rga.exr", {"R", "G", "A"}, Imf::FLOAT, 8, 4);
    img = readImage(dir / "rga.exr", "", &fi);
    ASSERT_EQ(img.channels(), 4);
    EXPECT_EQ(img.at(2, 3)[2], 0.0f);
    EXPECT_EQ(img.at(2, 3)[3], value(2, 3, 2));  // A sorts after R, G: decoded channel 2

    // Y, A: grey and alpha, and what this library writes for two channels.
    writeScanline(dir / "ya.exr", {"Y", "A"}, Imf::FLOAT, 8, 4);
    EXPECT_EQ(readImage(dir / "ya.exr", "", &fi).channels(), 2);
    EXPECT_TRUE(fi.warnings.empty()) << warningsOf(fi);
    const Image grey = pattern(6, 3, 2);
    writeImage(grey, dir / "grey.exr");
    EXPECT_EQ(readWithExr(dir / "grey.exr").channelNames, (std::vector<std::string>{"Y", "A"}));
    EXPECT_TRUE(sameBits(readImage(dir / "grey.exr", "", &fi), grey));
    EXPECT_TRUE(fi.warnings.empty()) << warningsOf(fi);

    // Refused, naming the channels: CIE XYZ (with W), names that are neither colour nor luminance.
    const std::vector<std::pair<std::vector<std::string>, std::string>> refused = {
        {{"X", "Y", "Z", "W"}, "CIE XYZ"}, {{"U", "V"}, "neither R,G,B"}, {{"N.x", "P.y"}, "every channel is in a layer"}};
    for (const auto& [names, why] : refused) {
        const std::string path = dir / "refused.exr";
        writeScanline(path, names, Imf::FLOAT, 8, 4);
        try {
            (void)readImage(path);
            ADD_FAILURE() << names[0] << "... was read";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), Error::Kind::Input);
            EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(names[0] + "," + names[1]), std::string::npos) << e.what();
        }
    }
    // One channel, whatever its name, is grey.
    writeScanline(dir / "z.exr", {"Z"}, Imf::FLOAT, 8, 4);
    EXPECT_EQ(readImage(dir / "z.exr", "", &fi).channels(), 1);
    EXPECT_TRUE(fi.warnings.empty()) << warningsOf(fi);
}

// R, G in a file with this library's tags is grey and alpha: its writer named two channels so
// before it wrote Y, A.
TEST(Exr, TaggedRedGreenFilesOfThisLibraryStayGreyAndAlpha) {
    TempDir dir;
    const std::string path = dir / "old.exr";
    Imf::Header header(4, 2);
    for (const char* n : {"R", "G"}) header.channels().insert(n, Imf::Channel(Imf::FLOAT));
    header.insert("envmap:format", Imf::StringAttribute("sphere"));
    std::vector<float> px(4 * 2 * 2, 0.5f);
    Imf::FrameBuffer fb;
    for (int c = 0; c < 2; ++c)
        fb.insert(std::string(1, "RG"[c]), Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(px.data() + c), 2 * sizeof(float),
                                                      2 * sizeof(float) * 4));
    {
        Imf::OutputFile out(path.c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(2);
    }
    FileInfo fi;
    EXPECT_EQ(readImage(path, "", &fi).channels(), 2);
    EXPECT_TRUE(fi.warnings.empty()) << warningsOf(fi);
}

namespace {

// A multi-part file: part p has `names[p]` channels (float), `envmap[p]` an envmap attribute
// (lat-long), every value 10 * p + 1.
void writeParts(const std::string& path, const std::vector<std::vector<std::string>>& names, std::vector<bool> envmap,
                int w = 16, int h = 8) {
    std::vector<Imf::Header> headers(names.size(), Imf::Header(w, h));
    for (std::size_t p = 0; p < names.size(); ++p) {
        headers[p].setName("part" + std::to_string(p));
        headers[p].setType(Imf::SCANLINEIMAGE);
        for (const std::string& n : names[p]) headers[p].channels().insert(n, Imf::Channel(Imf::FLOAT));
        if (envmap[p]) Imf::addEnvmap(headers[p], Imf::ENVMAP_LATLONG);
    }
    Imf::MultiPartOutputFile out(path.c_str(), headers.data(), int(headers.size()));
    for (std::size_t p = 0; p < names.size(); ++p) {
        std::vector<float> px(std::size_t(w) * std::size_t(h), 10.0f * float(p) + 1.0f);
        Imf::OutputPart part(out, int(p));
        Imf::FrameBuffer fb;
        for (const std::string& n : names[p])
            fb.insert(n, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(px.data()), sizeof(float), sizeof(float) * std::size_t(w)));
        part.setFrameBuffer(fb);
        part.writePixels(h);
    }
}

}  // namespace

// A multi-part file is read from the part with an envmap attribute, else the first with colour
// channels, and says which part it read and which it left out; ReadOptions::part picks another
// by index or name.
TEST(Exr, MultiPartFilesSayWhichPartWasRead) {
    TempDir dir;
    const std::string path = dir / "parts.exr";
    FileInfo fi;
    writeParts(path, {{"Z"}, {"R", "G", "B"}, {"R", "G", "B"}}, {false, false, true});
    EnvMap m = readEnvMap(path, {}, &fi);
    EXPECT_EQ(m.face(0).at(0, 0)[0], 21.0f);  // part 2: the envmap attribute
    EXPECT_EQ(m.format(), Format::LatLong);
    EXPECT_NE(warningsOf(fi).find("read part 2 (\"part2\"), the first with an envmap attribute"), std::string::npos)
        << warningsOf(fi);
    EXPECT_NE(warningsOf(fi).find("left out 0 (\"part0\"), 1 (\"part1\")"), std::string::npos) << warningsOf(fi);

    writeParts(path, {{"Z"}, {"R", "G", "B"}}, {false, false});
    Image img = readImage(path, "", &fi);
    EXPECT_EQ(img.channels(), 3);
    EXPECT_EQ(img.at(0, 0)[0], 11.0f);  // part 1: the first with R, G, B
    EXPECT_NE(warningsOf(fi).find("the first with R, G, B or Y channels"), std::string::npos) << warningsOf(fi);

    ReadOptions o;
    for (const char* which : {"0", "part0"}) {
        o.part = which;
        m = readEnvMap(path, o, &fi);
        EXPECT_EQ(m.channels(), 1);
        EXPECT_EQ(m.face(0).at(0, 0)[0], 1.0f) << which;
        EXPECT_NE(warningsOf(fi).find("read part 0 (\"part0\"), as asked"), std::string::npos) << warningsOf(fi);
    }
    for (const char* bad : {"2", "beauty"}) {
        o.part = bad;
        try {
            (void)readEnvMap(path, o);
            ADD_FAILURE() << "part " << bad << " was read";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), Error::Kind::Usage);
            EXPECT_NE(std::string(e.what()).find("0 (\"part0\"), 1 (\"part1\")"), std::string::npos) << e.what();
        }
    }
    // One part: nothing to say.
    writeParts(path, {{"R", "G", "B"}}, {false});
    (void)readImage(path, "", &fi);
    EXPECT_TRUE(fi.warnings.empty()) << warningsOf(fi);
}

// The image is the display window (OpenEXR: the data window holds the stored pixels, and may be
// smaller, larger or offset): a 64 x 64 crop of a 128 x 64 lat-long is read as that lat-long,
// 0 outside the crop, not as a 64 x 64 sphere map; stored pixels outside the display window
// are left out; either way a warning names both windows.
TEST(Exr, TheDisplayWindowIsTheImage) {
    TempDir dir;
    const auto write = [&](const std::string& path, Imath::Box2i display, Imath::Box2i data) {
        Imf::Header header(display, data);
        for (const char* n : {"R", "G", "B"}) header.channels().insert(n, Imf::Channel(Imf::HALF));
        const int w = data.max.x - data.min.x + 1, h = data.max.y - data.min.y + 1;
        std::vector<half> px(std::size_t(w) * std::size_t(h) * 3);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < 3; ++c)
                    px[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3 + std::size_t(c)] =
                        half(value(x + data.min.x, y + data.min.y, c));
        Imf::FrameBuffer fb;
        const std::ptrdiff_t shift = -(std::ptrdiff_t(data.min.x) + std::ptrdiff_t(data.min.y) * w) * 3;
        for (int c = 0; c < 3; ++c)
            fb.insert(std::string(1, "RGB"[c]), Imf::Slice(Imf::HALF, reinterpret_cast<char*>(px.data() + shift + c),
                                                          3 * sizeof(half), 3 * sizeof(half) * std::size_t(w)));
        Imf::OutputFile out(path.c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(h);
    };
    FileInfo fi;
    const std::string crop = dir / "crop.exr";
    write(crop, Imath::Box2i({0, 0}, {127, 63}), Imath::Box2i({32, 0}, {95, 63}));
    const EnvMap m = readEnvMap(crop, {}, &fi);
    EXPECT_EQ(m.format(), Format::LatLong);
    EXPECT_EQ(m.faceWidth(), 128);
    EXPECT_EQ(m.faceHeight(), 64);
    EXPECT_EQ(m.face(0).at(40, 10)[1], value(40, 10, 1));
    EXPECT_EQ(m.face(0).at(10, 10)[1], 0.0f);
    EXPECT_EQ(m.face(0).at(100, 63)[0], 0.0f);
    EXPECT_NE(warningsOf(fi).find("the data window (32,0)-(95,63) differs from the display window (0,0)-(127,63)"),
              std::string::npos)
        << warningsOf(fi);
    EXPECT_EQ(readFileInfo(crop).width, 128);
    EXPECT_EQ(readFileInfo(crop).warnings, fi.warnings);

    // Overscan and an offset display window: the display window's pixels only.
    const std::string over = dir / "over.exr";
    write(over, Imath::Box2i({10, 20}, {41, 35}), Imath::Box2i({0, 16}, {50, 40}));
    const Image img = readImage(over, "", &fi);
    ASSERT_EQ(img.width(), 32);
    ASSERT_EQ(img.height(), 16);
    bool same = true;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 32; ++x)
            for (int c = 0; c < 3; ++c) same &= img.at(x, y)[c] == value(x + 10, y + 20, c);
    EXPECT_TRUE(same);
    EXPECT_NE(warningsOf(fi).find("the stored pixels outside it left out"), std::string::npos) << warningsOf(fi);

    // Partly overlapping: both at once.
    const std::string part = dir / "part.exr";
    write(part, Imath::Box2i({0, 0}, {15, 7}), Imath::Box2i({8, -4}, {23, 3}));
    const Image p = readImage(part, "", &fi);
    EXPECT_EQ(p.at(9, 2)[0], value(9, 2, 0));
    EXPECT_EQ(p.at(9, 5)[0], 0.0f);
    EXPECT_EQ(p.at(3, 2)[0], 0.0f);
    EXPECT_NE(warningsOf(fi).find("left out and 0 where no pixel is stored"), std::string::npos) << warningsOf(fi);

    // A display window more than 64 times its stored part (a small file claiming a huge image of
    // zeros) is refused before anything is allocated.
    const std::string huge = dir / "huge.exr";
    write(huge, Imath::Box2i({0, 0}, {39999, 19999}), Imath::Box2i({0, 0}, {15, 7}));
    try {
        (void)readImage(huge);
        ADD_FAILURE() << "a 40000 x 20000 display window over 16 x 8 stored pixels was read";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::Input);
        EXPECT_NE(std::string(e.what()).find("more than 64 times the stored pixels"), std::string::npos) << e.what();
    }

    // No stored pixel in the image: refused.
    const std::string apart = dir / "apart.exr";
    write(apart, Imath::Box2i({0, 0}, {15, 7}), Imath::Box2i({100, 100}, {103, 101}));
    try {
        (void)readImage(apart);
        ADD_FAILURE() << "a file without a pixel in its display window was read";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::Input);
        EXPECT_NE(std::string(e.what()).find("lies outside the display window"), std::string::npos) << e.what();
    }
}

// Headers whose declared sizes pass the end of the file (a fuzzer's finds: OpenEXR 3.1 allocates
// a string attribute, libpng a text chunk, of its declared size before reading it) are input
// errors naming what claims too much, not gigabytes of memory; a header of no pixels (a
// Radiance file of width 0) is refused by readFileInfo as by readImage.
namespace {
std::string regressInput(const char* name) {
    std::ifstream in(std::string(ENVMAP_SOURCE_DIR "/tests/data/regress/") + name, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return bytes.empty() ? bytes : bytes.substr(1);  // the fuzzer's selector byte off
}
}  // namespace

TEST(CorruptHeaders, SizesPastTheEndOfTheFileAreRefusedBeforeTheDecoderAllocates) {
    TempDir dir;
    const struct {
        const char* input;
        const char* file;
        const char* says;
    } cases[] = {{"read_envmap-exr-string-attribute-size.bin", "big.exr", "claims"},
                 // a channel list read past its declared size, as OpenEXR reads it, moves the next
                 // attribute to where a huge size is found
                 {"read_envmap-exr-chlist-past-its-size.bin", "shifted.exr", "claims"},
                 {"read_envmap-png-text-chunk-length.bin", "big.png", "chunk 'tEXt' claims"},
                 {"read_envmap-hdr-zero-width.bin", "empty.hdr", "expected a positive size"}};
    for (const auto& c : cases) {
        SCOPED_TRACE(c.input);
        const std::string bytes = regressInput(c.input);
        ASSERT_GT(bytes.size(), 8u);
        const std::string path = dir / c.file;
        std::ofstream(path, std::ios::binary) << bytes;
        for (const bool headerOnly : {false, true}) {
            try {
                if (headerOnly) (void)readFileInfo(path);
                else (void)readImage(path);
                ADD_FAILURE() << "read";
            } catch (const Error& e) {
                EXPECT_EQ(e.kind(), Error::Kind::Input);
                EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << e.what();
            }
        }
    }
}
