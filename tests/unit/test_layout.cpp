// Layouts (envmap/layout.h): pack/unpack round trips for every format and layout, crosses
// that join continuously, OpenEXR's cube orientation against ImfEnvmap's own formulas,
// shape detection and the errors for impossible shapes.
#include "support/directions.h"
#include <envmap/error.h>
#include <envmap/layout.h>
#include <envmap/mapping/cube.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace envmap;
using envmap::test::angleBetween;

namespace {

EnvMap randomMap(Format f, int size, int channels, Grid grid, unsigned seed) {
    EnvMap m(f, size, channels, grid);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-10.0f, 10.0f);
    for (float& v : m.storage().pixels()) v = u(rng);
    return m;
}

// A cube whose texels hold the unit direction of their own centre (GL faces, mapping/cube.h).
EnvMap directionCube(int n, Grid grid) {
    EnvMap m(Format::Cube, n, 3, grid);
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const Vec3d d = cube::toDirection(f, gridCentre<double>(grid, x, n), gridCentre<double>(grid, y, n));
                float* p = m.face(f).at(x, y);
                p[0] = float(d.x);
                p[1] = float(d.y);
                p[2] = float(d.z);
            }
    return m;
}

// Every single-image layout the format can be stored in.
std::vector<Layout> layoutsFor(Format f) {
    std::vector<Layout> r;
    for (const ModeName<Layout>& l : modeNames(Layout{}))
        if (modeName(l.value) == l.name && l.value != Layout::Auto && l.value != Layout::Separate && layoutValidFor(f, l.value))
            r.push_back(l.value);
    return r;
}

}  // namespace

TEST(Layout, PackUnpackRoundTripIsExactForEveryFormatAndLayout) {
    for (Format f : kAllFormats)
        for (Layout l : layoutsFor(f))
            for (int channels : {1, 3, 4}) {
                const int size = f == Format::LatLong ? 24 : 8;
                const Grid grid = l == Layout::ExrCube ? Grid::Node : Grid::Cell;
                const EnvMap m = randomMap(f, size, channels, grid, 7u + unsigned(channels));
                const Image packed = packLayout(m, l);
                const EnvMap back = unpackLayout(packed.view(), f, l, grid);
                SCOPED_TRACE(std::string(toString(f)) + "/" + std::string(toString(l)));
                EXPECT_EQ(back.format(), f);
                EXPECT_EQ(back.layout(), l);
                EXPECT_EQ(back.grid(), grid);
                EXPECT_EQ(back.size(), m.size());
                EXPECT_EQ(back.storage().pixels(), m.storage().pixels());
            }
}

TEST(Layout, PackedShapesMatchTheLayoutPictures) {
    const EnvMap c = randomMap(Format::Cube, 5, 3, Grid::Node, 1);
    struct S { Layout l; int w, h; };
    for (S s : {S{Layout::HCross, 20, 15}, S{Layout::VCross, 15, 20}, S{Layout::HStrip, 30, 5},
                S{Layout::VStrip, 5, 30}, S{Layout::ExrCube, 5, 30}}) {
        const Image p = packLayout(c, s.l);
        EXPECT_EQ(p.width(), s.w) << toString(s.l);
        EXPECT_EQ(p.height(), s.h) << toString(s.l);
    }
    const Image sbs = packLayout(randomMap(Format::Paraboloid, 6, 3, Grid::Cell, 2), Layout::SideBySide);
    EXPECT_EQ(sbs.width(), 12);
    EXPECT_EQ(sbs.height(), 6);
}

TEST(Layout, StripsAndCrossesStoreGlFacesAsIsWithVCrossMinusZTurned) {
    const int n = 4;
    const EnvMap m = randomMap(Format::Cube, n, 1, Grid::Cell, 3);
    const Image hc = packLayout(m, Layout::HCross), vc = packLayout(m, Layout::VCross);
    const Image hs = packLayout(m, Layout::HStrip), vs = packLayout(m, Layout::VStrip);
    // Cells of the crosses (layout.h): +X (2,1), -X (0,1), +Y (1,0), -Y (1,2), +Z (1,1), -Z (3,1) / (1,3).
    const int hcCell[6][2] = {{2, 1}, {0, 1}, {1, 0}, {1, 2}, {1, 1}, {3, 1}};
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const float v = m.face(f).at(x, y)[0];
                EXPECT_EQ(hc.at(hcCell[f][0] * n + x, hcCell[f][1] * n + y)[0], v);
                EXPECT_EQ(hs.at(f * n + x, y)[0], v);
                EXPECT_EQ(vs.at(x, f * n + y)[0], v);
                if (f == cube::NegZ) EXPECT_EQ(vc.at(n + (n - 1 - x), 3 * n + (n - 1 - y))[0], v);
                else EXPECT_EQ(vc.at(hcCell[f][0] * n + x, hcCell[f][1] * n + y)[0], v);
            }
    // Unused cells are zero.
    EXPECT_EQ(hc.at(0, 0)[0], 0.0f);
    EXPECT_EQ(vc.at(2 * n, 3 * n)[0], 0.0f);
}

// Every pair of neighbouring texels of a packed cross, inside a face or across a shared edge,
// holds nearby directions: no more apart than neighbours at a face centre (2/N rad for the
// cell grid, the largest spacing on a cube face). A wrong cell or turn jumps by ~90 degrees.
TEST(Layout, CrossesJoinContinuouslyAcrossEverySharedEdge) {
    const int n = 16;
    const EnvMap m = directionCube(n, Grid::Cell);
    const double bound = 2.0 / n * 1.01;
    for (Layout l : {Layout::HCross, Layout::VCross}) {
        const Image p = packLayout(m, l);
        auto used = [&](int x, int y) {
            const float* t = p.at(x, y);
            return t[0] != 0.0f || t[1] != 0.0f || t[2] != 0.0f;
        };
        auto dir = [&](int x, int y) {
            const float* t = p.at(x, y);
            return Vec3d(t[0], t[1], t[2]);
        };
        int crossings = 0;
        double worst = 0.0;
        for (int y = 0; y < p.height(); ++y)
            for (int x = 0; x < p.width(); ++x) {
                if (!used(x, y)) continue;
                for (auto [dx, dy] : {std::pair{1, 0}, std::pair{0, 1}}) {
                    const int x2 = x + dx, y2 = y + dy;
                    if (x2 >= p.width() || y2 >= p.height() || !used(x2, y2)) continue;
                    const double a = angleBetween(dir(x, y), dir(x2, y2));
                    worst = std::max(worst, a);
                    if ((dx && x2 % n == 0) || (dy && y2 % n == 0)) ++crossings;
                }
            }
        // Shared edges of n texels each: HCross -X|+Z|+X|-Z and +Y/+Z/-Y; VCross -X|+Z|+X and +Y/+Z/-Y/-Z.
        EXPECT_EQ(crossings, 5 * n) << toString(l);
        EXPECT_LT(worst, bound) << toString(l);
    }
}

// ImfEnvmap.cpp (OpenEXR), namespace CubeMap, restated in tests/support/directions.h.
TEST(Layout, ExrCubeMatchesImfEnvmapCubeMapFormulas) {
    const int n = 9;
    const EnvMap m = directionCube(n, Grid::Node);
    const double worst = test::worstImfCubeAngle(packLayout(m, Layout::ExrCube), n);
    EXPECT_LT(worst, 1e-6);
    EXPECT_EQ(m.grid(), Grid::Node);
}

TEST(Layout, ExrCubeUnpackForcesTheNodeGrid) {
    const EnvMap m = randomMap(Format::Cube, 4, 3, Grid::Node, 5);
    const Image p = packLayout(m, Layout::ExrCube);
    EXPECT_EQ(unpackLayout(p.view(), Format::Cube, Layout::ExrCube, Grid::Cell).grid(), Grid::Node);
    EXPECT_THROW(packLayout(randomMap(Format::Cube, 4, 3, Grid::Cell, 5), Layout::ExrCube), Error);
}

TEST(Layout, DetectLayoutFromEveryAspect) {
    struct C { int w, h; std::optional<Format> hint; bool found; Format f; Layout l; };
    const std::vector<C> cases{
        {1024, 512, std::nullopt, true, Format::LatLong, Layout::Single},
        {512, 512, std::nullopt, true, Format::Sphere, Layout::Single},
        {512, 384, std::nullopt, true, Format::Cube, Layout::HCross},
        {384, 512, std::nullopt, true, Format::Cube, Layout::VCross},
        {768, 128, std::nullopt, true, Format::Cube, Layout::HStrip},
        {128, 768, std::nullopt, true, Format::Cube, Layout::VStrip},
        {1024, 512, Format::Paraboloid, true, Format::Paraboloid, Layout::SideBySide},
        {1024, 512, Format::LatLong, true, Format::LatLong, Layout::Single},
        {512, 384, Format::Cube, true, Format::Cube, Layout::HCross},
        {512, 512, Format::Sphere, true, Format::Sphere, Layout::Single},
        {1000, 600, std::nullopt, false, Format::Cube, Layout::Auto},   // 5:3
        {513, 384, std::nullopt, false, Format::Cube, Layout::Auto},    // almost 4:3
        {1024, 512, Format::Cube, false, Format::Cube, Layout::Auto},   // 2:1 is no cube
        {512, 512, Format::LatLong, false, Format::Cube, Layout::Auto}, // 1:1 is no lat-long
        {512, 384, Format::Sphere, false, Format::Cube, Layout::Auto},
        {0, 0, std::nullopt, false, Format::Cube, Layout::Auto},
        {-4, -3, std::nullopt, false, Format::Cube, Layout::Auto},
    };
    for (const C& c : cases) {
        const auto d = detectLayout(c.w, c.h, c.hint);
        SCOPED_TRACE(std::to_string(c.w) + "x" + std::to_string(c.h));
        ASSERT_EQ(d.has_value(), c.found);
        if (!d) continue;
        EXPECT_EQ(d->format, c.f);
        EXPECT_EQ(d->layout, c.l);
    }
}

TEST(Layout, WrongShapesAreInputErrorsSayingWhatWasExpected) {
    Image img(30, 20, 3);
    try {
        unpackLayout(img.view(), Format::Cube, Layout::HCross);
        FAIL() << "a 30x20 image was accepted as a horizontal cross";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::Input);
        EXPECT_NE(std::string(e.what()).find("30x20"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("4N x 3N"), std::string::npos) << e.what();
    }
    EXPECT_THROW(unpackLayout(img.view(), Format::LatLong, Layout::Single), Error);
    EXPECT_THROW(unpackLayout(img.view(), Format::Sphere, Layout::Single), Error);
    EXPECT_THROW(unpackLayout(img.view(), Format::Paraboloid, Layout::SideBySide), Error);
    EXPECT_THROW(unpackLayout(img.view(), Format::Cube, Layout::ExrCube), Error);
    // Layouts that do not suit the format are usage errors.
    try {
        unpackLayout(img.view(), Format::LatLong, Layout::HCross);
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::Usage);
    }
    const EnvMap cubeMap = randomMap(Format::Cube, 4, 3, Grid::Cell, 9);
    EXPECT_THROW(packLayout(cubeMap, Layout::Single), Error);
    EXPECT_THROW(packLayout(cubeMap, Layout::Separate), Error);
    EXPECT_THROW(packLayout(randomMap(Format::LatLong, 8, 3, Grid::Cell, 9), Layout::SideBySide), Error);
}

TEST(Layout, ExpectedShapesAndFaceNames) {
    EXPECT_NE(expectedShapes(Format::Cube).find("4N x 3N"), std::string::npos);
    EXPECT_NE(expectedShapes(Format::LatLong).find("2N x N"), std::string::npos);
    const std::string all = expectedShapes(std::nullopt);
    for (const char* s : {"lat-long", "sphere", "cube", "paraboloid"}) EXPECT_NE(all.find(s), std::string::npos) << s;
    EXPECT_EQ(separateFaceNames(Format::Cube), (std::vector<std::string>{"+X", "-X", "+Y", "-Y", "+Z", "-Z"}));
    EXPECT_EQ(separateFaceNames(Format::Paraboloid), (std::vector<std::string>{"front", "back"}));
    for (int f = 0; f < 6; ++f) EXPECT_EQ(separateFaceNames(Format::Cube)[std::size_t(f)], cube::faceName(f));
    EXPECT_THROW(separateFaceNames(Format::LatLong), Error);
    // The other namings, in face order +X -X +Y -Y +Z -Z (three.js CubeTextureLoader's px, nx,
    // py, ny, pz, nz); the equi-angular cube has the cube's, the paraboloid front/back in every one.
    using V = std::vector<std::string>;
    EXPECT_EQ(separateFaceNames(Format::Cube, FaceNaming::Short), (V{"px", "nx", "py", "ny", "pz", "nz"}));
    EXPECT_EQ(separateFaceNames(Format::Cube, FaceNaming::Long), (V{"posx", "negx", "posy", "negy", "posz", "negz"}));
    EXPECT_EQ(separateFaceNames(Format::Cube, FaceNaming::Words), (V{"right", "left", "top", "bottom", "front", "back"}));
    for (const auto& n : modeNames(FaceNaming{})) {
        EXPECT_EQ(separateFaceNames(Format::Eac, n.value), separateFaceNames(Format::Cube, n.value));
        EXPECT_EQ(separateFaceNames(Format::Paraboloid, n.value), (V{"front", "back"}));
    }
    EXPECT_EQ(parseMode<FaceNaming>("words"), FaceNaming::Words);
}
