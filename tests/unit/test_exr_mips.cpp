// Mip-mapped OpenEXR outputs (WriteOptions::mips; io/map_mips.cpp, io/exr.cpp): tiled files of
// OpenEXR's MIPMAP_LEVELS, ROUND_DOWN, read back here level by level with OpenEXR's own tiled
// reader. While a map's faces halve, each level's texel is the mean of its 2 x 2 children at the
// level above weighted by their exact solid angles (recomputed here in double from the file's
// own levels); the levels below the smallest map hold its mean over the sphere.
#include "support/cli_run.h"

#include <envmap/analyze.h>
#include <envmap/error.h>
#include <envmap/formats.h>
#include <envmap/io.h>
#include <envmap/layout.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfTiledInputFile.h>
#include <Imath/half.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

using namespace envmap;
using test::TempDir;

namespace {

struct Level {
    int width = 0, height = 0;
    std::vector<float> px;  // RGB
    const float* at(int x, int y) const { return &px[(std::size_t(y) * width + x) * 3]; }
};

std::vector<Level> readLevels(const std::string& path, Imf::LevelMode& mode, Imf::LevelRoundingMode& rounding) {
    Imf::TiledInputFile in(path.c_str());
    mode = in.header().tileDescription().mode;
    rounding = in.header().tileDescription().roundingMode;
    std::vector<Level> levels;
    for (int l = 0; l < in.numLevels(); ++l) {
        Level lv;
        lv.width = in.levelWidth(l), lv.height = in.levelHeight(l);
        lv.px.resize(std::size_t(lv.width) * lv.height * 3);
        Imf::FrameBuffer fb;
        const char* names[3] = {"R", "G", "B"};
        for (int c = 0; c < 3; ++c)
            fb.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(lv.px.data() + c), 12, 12 * std::size_t(lv.width)));
        in.setFrameBuffer(fb);
        in.readTiles(0, in.numXTiles(l) - 1, 0, in.numYTiles(l) - 1, l);
        levels.push_back(std::move(lv));
    }
    return levels;
}

EnvMap pattern(Format f, int size) {
    EnvMap m(f, size, 3);
    auto& px = m.storage().pixels();
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = 0.25f + float((i * 2654435761u) % 997) / 97.0f;
    return m;
}

}  // namespace

TEST(ExrMips, LevelsAreSolidAngleMeansOfTheirChildren) {
    TempDir dir;
    const struct {
        Format format;
        int size;
        Layout layout;
        int mapLevels;  // levels that hold the map itself
    } cases[] = {{Format::LatLong, 64, Layout::Single, 6},    // 64x32 .. 2x1, then 1x1
                 {Format::Cube, 16, Layout::HCross, 5},       // faces 16 .. 1, then 2x1 and 1x1 of a 4x3 cross
                 {Format::Sphere, 32, Layout::Single, 6},     // 32 .. 1, the rim's texels by their part inside
                 {Format::Paraboloid, 8, Layout::SideBySide, 4}};
    for (const auto& c : cases) {
        SCOPED_TRACE(std::string(toString(c.format)));
        const EnvMap m = pattern(c.format, c.size);
        WriteOptions o;
        o.mips = true;
        o.layout = c.layout;
        const std::string path = dir / "m.exr";
        const WriteReport r = writeEnvMap(m, path, o);
        Imf::LevelMode mode;
        Imf::LevelRoundingMode rounding;
        const std::vector<Level> levels = readLevels(path, mode, rounding);
        EXPECT_EQ(mode, Imf::MIPMAP_LEVELS);
        EXPECT_EQ(rounding, Imf::ROUND_DOWN);
        ASSERT_EQ(r.mipLevels, int(levels.size()));
        // Level 0 is the map as written without mips.
        const Image packed = packLayout(m, c.layout);
        ASSERT_EQ(levels[0].width, packed.width());
        for (int y = 0; y < packed.height(); ++y)
            for (int x = 0; x < packed.width(); ++x)
                for (int k = 0; k < 3; ++k) ASSERT_EQ(levels[0].at(x, y)[k], packed.at(x, y)[k]);
        // Each map level from the one above, in double: unpack both, weigh the children.
        for (int l = 1; l < c.mapLevels; ++l) {
            const int n = c.size >> (l - 1);
            const EnvMap fine = unpackLayout(ConstImageView(levels[l - 1].px.data(), levels[l - 1].width, levels[l - 1].height, 3,
                                                            std::ptrdiff_t(levels[l - 1].width) * 3),
                                             c.format, c.layout);
            const EnvMap coarse = unpackLayout(ConstImageView(levels[l].px.data(), levels[l].width, levels[l].height, 3,
                                                              std::ptrdiff_t(levels[l].width) * 3),
                                               c.format, c.layout);
            ASSERT_EQ(coarse.size(), n / 2);
            double worst = 0;
            for (int f = 0; f < coarse.faceCount(); ++f)
                for (int y = 0; y < coarse.faceHeight(); ++y)
                    for (int x = 0; x < coarse.faceWidth(); ++x)
                        for (int k = 0; k < 3; ++k) {
                            double s = 0, w = 0;
                            for (int j = 0; j < 2; ++j)
                                for (int i = 0; i < 2; ++i) {
                                    const double om = texelSolidAngle(c.format, Grid::Cell, n, f, 2 * x + i, 2 * y + j);
                                    s += om * fine.face(f).at(2 * x + i, 2 * y + j)[k];
                                    w += om;
                                }
                            const double want = w > 0 ? s / w : 0.0;
                            worst = std::max(worst, std::abs(coarse.face(f).at(x, y)[k] - want) / std::max(1.0, std::abs(want)));
                        }
            EXPECT_LT(worst, 4e-7) << "level " << l;
        }
        // Below the smallest map: its mean over the sphere, everywhere.
        const Level& last = levels[std::size_t(c.mapLevels - 1)];
        const EnvMap smallest = unpackLayout(ConstImageView(last.px.data(), last.width, last.height, 3, std::ptrdiff_t(last.width) * 3),
                                             c.format, c.layout);
        double s = 0, w = 0;
        for (int f = 0; f < smallest.faceCount(); ++f)
            for (int y = 0; y < smallest.faceHeight(); ++y)
                for (int x = 0; x < smallest.faceWidth(); ++x) {
                    const double om = texelSolidAngle(c.format, Grid::Cell, smallest.size(), f, x, y);
                    s += om * smallest.face(f).at(x, y)[0];
                    w += om;
                }
        for (std::size_t l = std::size_t(c.mapLevels); l < levels.size(); ++l)
            for (int y = 0; y < levels[l].height; ++y)
                for (int x = 0; x < levels[l].width; ++x) EXPECT_NEAR(levels[l].at(x, y)[0], s / w, 1e-6 * s / w) << "level " << l;
        // The library reads level 0 back.
        const EnvMap back = readEnvMap(path);
        EXPECT_EQ(back.format(), c.format);
        EXPECT_EQ(back.storage().pixels(), m.storage().pixels());
    }
}

// The white furnace: a constant map is that constant at every level, exactly; in half too.
TEST(ExrMips, ConstantMapsStayConstantAtEveryLevel) {
    TempDir dir;
    for (bool half : {false, true}) {
        EnvMap m(Format::LatLong, 128, 3);
        for (float& v : m.storage().pixels()) v = 0.7f;
        WriteOptions o;
        o.mips = true;
        o.half = half;
        const std::string path = dir / "w.exr";
        writeEnvMap(m, path, o);
        Imf::LevelMode mode;
        Imf::LevelRoundingMode rounding;
        for (const Level& l : readLevels(path, mode, rounding))
            for (float v : l.px) ASSERT_EQ(v, half ? float(::half(0.7f)) : 0.7f);
    }
}

// What the rule cannot hold is refused before anything is written.
TEST(ExrMips, NodeGridsOddSizesAndFaceFilesAreRefused) {
    TempDir dir;
    WriteOptions o;
    o.mips = true;
    const std::string path = dir / "x.exr";
    EXPECT_THROW(writeEnvMap(EnvMap(Format::LatLong, 64, 3, Grid::Node), path, o), Error);
    EXPECT_THROW(writeEnvMap(EnvMap(Format::Cube, 12, 3), path, o), Error);
    EXPECT_THROW(writeEnvMap(EnvMap(Format::Cube, 8, 3), dir / "f_%.exr", o), Error);
    EXPECT_THROW(writeEnvMap(EnvMap(Format::LatLong, 64, 3), dir / "x.png", o), Error);
    EXPECT_FALSE(std::filesystem::exists(path));
}
