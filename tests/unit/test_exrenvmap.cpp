// Interoperability with OpenEXR's exrenvmap (Debian package `openexr`): it converts our
// lat-long EXR (written with the envmap attribute) to a cube and back, and reads our cube.
// Its face conventions are learnt by feeding it a map whose texels hold their own direction,
// not assumed; then a smooth analytic environment is compared direction by direction.
// Skipped when /usr/bin/exrenvmap is not installed.
#include "support/directions.h"
#include <envmap/convert.h>
#include <envmap/error.h>
#include <envmap/io.h>
#include <envmap/layout.h>
#include <envmap/mapping/cube.h>
#include <envmap/mapping/latlong.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <unistd.h>

using namespace envmap;
using envmap::test::angleBetween;
namespace fs = std::filesystem;

namespace {

const char* kExrenvmap = "/usr/bin/exrenvmap";

class Scratch {
public:
    Scratch() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path_ = fs::temp_directory_path() / ("envmap_exrenvmap_" + std::to_string(::getpid()) + "_" + info->name());
        fs::remove_all(path_);
        fs::create_directories(path_);
    }
    ~Scratch() { fs::remove_all(path_); }
    std::string operator/(const std::string& n) const { return (path_ / n).string(); }

private:
    fs::path path_;
};

int exrenvmap(const std::string& args) {
    return std::system((std::string(kExrenvmap) + " " + args + " > /dev/null 2>&1").c_str());
}

// Fills every texel of a map with fn(direction of the texel centre).
EnvMap fill(Format f, int size, Grid grid, const std::function<Vec3d(const Vec3d&)>& fn) {
    EnvMap m(f, size, 3, grid);
    for (int face = 0; face < m.faceCount(); ++face)
        for (int y = 0; y < m.faceHeight(); ++y)
            for (int x = 0; x < m.faceWidth(); ++x) {
                const Vec3d d = faceToDirection(f, face, gridCentre<double>(grid, x, m.faceWidth()),
                                                gridCentre<double>(grid, y, m.faceHeight()));
                const Vec3d v = fn(d);
                float* p = m.face(face).at(x, y);
                p[0] = float(v.x);
                p[1] = float(v.y);
                p[2] = float(v.z);
            }
    return m;
}

// A smooth environment (degree <= 2 in the direction), values between about 0.3 and 3.
Vec3d analytic(const Vec3d& d) {
    return {1.2 + 0.5 * d.x + 0.4 * d.y * d.z, 2.0 + 0.6 * d.y - 0.5 * d.x * d.x, 1.5 + 0.7 * d.z + 0.3 * d.x * d.y};
}

Vec3d texel(const EnvMap& m, int face, int x, int y) {
    const float* p = m.face(face).at(x, y);
    return {p[0], p[1], p[2]};
}

double maxRelError(const EnvMap& m, const std::function<Vec3d(int, int, int)>& expected) {
    double worst = 0;
    for (int f = 0; f < m.faceCount(); ++f)
        for (int y = 0; y < m.faceHeight(); ++y)
            for (int x = 0; x < m.faceWidth(); ++x) {
                const Vec3d a = texel(m, f, x, y), e = expected(f, x, y);
                for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(a[c] - e[c]) / std::abs(e[c]));
            }
    return worst;
}

}  // namespace

// exrenvmap's cube, read as raw pixels, holds at each stored texel the direction ImfEnvmap's
// CubeMap formulas give for it (restated in test_layout.cpp); and our ExrCube reading of it
// turns it into GL faces whose texels hold cube::toDirection on the node grid.
TEST(Exrenvmap, LearnsItsCubeFaceConventionsFromADirectionMap) {
    if (!fs::exists(kExrenvmap)) GTEST_SKIP() << "exrenvmap (Debian package openexr) is not installed";
    Scratch dir;
    const int w = 512, n = 32;
    writeEnvMap(fill(Format::LatLong, w, Grid::Node, [](const Vec3d& d) { return d; }), dir / "dirs.exr");
    ASSERT_EQ(exrenvmap("-c -w " + std::to_string(n) + " '" + (dir / "dirs.exr") + "' '" + (dir / "cube.exr") + "'"), 0);

    const Image raw = readImage(dir / "cube.exr");
    ASSERT_EQ(raw.width(), n);
    ASSERT_EQ(raw.height(), 6 * n);
    const double worstRaw = test::worstImfCubeAngle(raw, n);
    // Its filter (radius 1 texel, 5x5 samples) and half output keep each texel's mean
    // direction within 2e-3 rad (measured 4e-4), against a texel spacing of 2/(N-1) = 0.065
    // rad; any flip or swap of a face would be off by tenths of a radian or more.
    EXPECT_LT(worstRaw, 2e-3) << "exrenvmap's cube faces differ from ImfEnvmap's formulas";

    const EnvMap m = readEnvMap(dir / "cube.exr");
    ASSERT_EQ(m.format(), Format::Cube);
    EXPECT_EQ(m.layout(), Layout::ExrCube);
    EXPECT_EQ(m.grid(), Grid::Node);
    double worstGl = 0;
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const Vec3d e = cube::toDirection(f, gridCentre<double>(Grid::Node, x, n), gridCentre<double>(Grid::Node, y, n));
                worstGl = std::max(worstGl, angleBetween(texel(m, f, x, y), e));
            }
    EXPECT_LT(worstGl, 2e-3);
    // Negative control: the same file taken as a GL vertical strip (no flips) does not agree.
    ReadOptions asGl;
    asGl.layout = Layout::VStrip;
    asGl.grid = Grid::Node;
    const EnvMap wrong = readEnvMap(dir / "cube.exr", asGl);
    double worstWrong = 0;
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const Vec3d e = cube::toDirection(f, gridCentre<double>(Grid::Node, x, n), gridCentre<double>(Grid::Node, y, n));
                worstWrong = std::max(worstWrong, angleBetween(texel(wrong, f, x, y), e));
            }
    EXPECT_GT(worstWrong, 1.0);
    std::printf("  exrenvmap direction cube: worst angle %.2e rad (raw, ImfEnvmap) / %.2e rad (ours, GL)\n",
                worstRaw, worstGl);
}

// A smooth environment: lat-long -> cube by exrenvmap agrees with our conversion and with the
// truth; its cube -> lat-long likewise; and it reads the cube we write.
TEST(Exrenvmap, AgreesWithOurConversionsDirectionByDirection) {
    if (!fs::exists(kExrenvmap)) GTEST_SKIP() << "exrenvmap (Debian package openexr) is not installed";
    Scratch dir;
    const int w = 512, n = 64;
    const EnvMap ll = fill(Format::LatLong, w, Grid::Node, analytic);
    writeEnvMap(ll, dir / "ll.exr");
    ASSERT_EQ(readFileInfo(dir / "ll.exr").exrEnvmap, "latlong");
    ASSERT_EQ(exrenvmap("-c -w " + std::to_string(n) + " '" + (dir / "ll.exr") + "' '" + (dir / "theirs.exr") + "'"), 0);
    const EnvMap theirs = readEnvMap(dir / "theirs.exr");
    ASSERT_EQ(theirs.size(), n);

    ConvertOptions co;
    co.to = Format::Cube;
    co.size = n;
    co.grid = Grid::Node;
    const EnvMap ours = convert(ll, co);
    auto truthCube = [&](int f, int x, int y) {
        return analytic(cube::toDirection(f, gridCentre<double>(Grid::Node, x, n), gridCentre<double>(Grid::Node, y, n)));
    };
    const double theirsVsTruth = maxRelError(theirs, truthCube);
    const double oursVsTruth = maxRelError(ours, truthCube);
    const double theirsVsOurs = maxRelError(theirs, [&](int f, int x, int y) { return texel(ours, f, x, y); });
    // Bounds: half output (2^-11 relative) plus exrenvmap's 1-texel filter and our bilinear
    // lookup on a degree-2 field sampled at ~0.7 degree spacing; measured values are printed.
    // (measured: 8e-4, 3e-5, 8e-4)
    EXPECT_LT(theirsVsTruth, 2e-3);
    EXPECT_LT(oursVsTruth, 2e-4);
    EXPECT_LT(theirsVsOurs, 2e-3);

    // Back to lat-long by exrenvmap, from its cube and from ours.
    writeEnvMap(ours, dir / "ours.exr");  // layout exr, envmap = cube
    const int w2 = 256;
    ASSERT_EQ(exrenvmap("-l -w " + std::to_string(w2) + " '" + (dir / "theirs.exr") + "' '" + (dir / "ll2.exr") + "'"), 0);
    ASSERT_EQ(exrenvmap("-l -w " + std::to_string(w2) + " '" + (dir / "ours.exr") + "' '" + (dir / "ll3.exr") + "'"), 0);
    const EnvMap ll2 = readEnvMap(dir / "ll2.exr"), ll3 = readEnvMap(dir / "ll3.exr");
    ASSERT_EQ(ll2.format(), Format::LatLong);
    EXPECT_EQ(ll2.grid(), Grid::Node);
    auto truthLl = [&](int, int x, int y) {
        return analytic(latlong::toDirection(gridCentre<double>(Grid::Node, x, w2), gridCentre<double>(Grid::Node, y, w2 / 2)));
    };
    co.to = Format::LatLong;
    co.size = w2;
    const EnvMap oursLl = convert(theirs, co);
    const double ll2VsTruth = maxRelError(ll2, truthLl);
    const double ll3VsTruth = maxRelError(ll3, truthLl);
    const double ll2VsOurs = maxRelError(ll2, [&](int f, int x, int y) { return texel(oursLl, f, x, y); });
    // (measured: 1.0e-3, 9e-4, 6e-4)
    EXPECT_LT(ll2VsTruth, 3e-3);
    EXPECT_LT(ll3VsTruth, 3e-3);
    EXPECT_LT(ll2VsOurs, 3e-3);
    std::printf("  exrenvmap vs truth: cube %.2e, lat-long %.2e (from its cube) %.2e (from ours); "
                "ours vs truth: cube %.2e; exrenvmap vs ours: cube %.2e, lat-long %.2e\n",
                theirsVsTruth, ll2VsTruth, ll3VsTruth, oursVsTruth, theirsVsOurs, ll2VsOurs);
}
