// The row paths of EnvSampler (locateRow, sampleRow) against the one-at-a-time calls they
// stand for: locateRow's SIMD lat-long places within a few ulps of latlong::toFace on
// ordinary and special vectors (seam, poles, zero, denormal, huge, non-finite), and
// sampleRow's results the same floats as sample() for every format, point filter, channel
// count and grid, on directions that reach every face edge, seam and pole; the SIMD
// bilinear kernel and normalizeRows on every instruction set this CPU runs, and the cube's
// row directions, to the bit.
#include "support/analytic_env.h"
#include "simd/rows.h"

#include <envmap/filter.h>
#include <envmap/formats.h>
#include <envmap/modes.h>
#include <envmap/mapping/cube.h>
#include <envmap/mapping/latlong.h>
#include <envmap/sampler.h>

#include <gtest/gtest.h>

#if ENVMAP_HAS_HWY
#include <hwy/targets.h>
#endif

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace envmap;

namespace {

std::vector<Vec3d> testDirections(int n, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g;
    std::vector<Vec3d> d;
    for (int i = 0; i < n; ++i) d.emplace_back(g(rng), g(rng), g(rng));
    const double inf = std::numeric_limits<double>::infinity(), nan = std::nan(""), tiny = 1e-310;
    // Seam (x = +-0, z < 0), poles, axes, zero, denormal, huge and non-finite vectors; each
    // also inside a group of ordinary ones so that both lane paths see it.
    const Vec3d special[] = {{0.0, 0.3, -1},  {-0.0, 0.3, -1}, {0, 1, 0},     {0, -1, 0},   {-0.0, -2, 0.0},
                             {1, 0, 0},       {-1, 0, 0},      {0, 0, 1},     {0, 0, -1},   {0, 0, 0},
                             {tiny, 0, tiny}, {1e300, 1e300, -1e300},            {inf, 0, 0}, {nan, 1, 0},
                             {1e-200, 1, 0},  {3, 1e-150, -2}, {-0.0, 0.0, -0.0}, {0.5, -0.0, -1e-17}};
    for (const Vec3d& s : special) {
        d.push_back(s);
        d.emplace_back(g(rng), g(rng), g(rng));
    }
    for (const Vec3d& s : special) d.push_back(s);
    return d;
}

// Every instruction set compiled in that this CPU runs (Highway's dispatch picks the best
// one; a CI machine may pick another).
std::vector<std::int64_t> simdTargets() {
#if ENVMAP_HAS_HWY
    return hwy::SupportedAndGeneratedTargets();
#else
    return {0};
#endif
}

void useTarget(std::int64_t target) {
#if ENVMAP_HAS_HWY
    hwy::SetSupportedTargetsForTest(target);
#else
    (void)target;
#endif
}

TEST(SamplerRows, LatLongLocateRowMatchesToFace) {
    const std::vector<Vec3d> dirs = testDirections(20000, 7);
    for (std::int64_t target : simdTargets()) {
        useTarget(target);
        std::vector<FaceUV<double>> rows(dirs.size());
        detail::locateLatLongRow(int(dirs.size()), dirs.data(), rows.data());
        double worst = 0;
        for (std::size_t i = 0; i < dirs.size(); ++i) {
            const FaceUV<double> s = latlong::toFace(dirs[i]);
            ASSERT_EQ(rows[i].face, s.face) << i;
            // On the seam u = 0 and u = 1 are the same direction; atan2's sign of zero picks
            // one end, and the lanes must pick the same.
            const double du = std::abs(rows[i].u - s.u), dv = std::abs(rows[i].v - s.v);
            worst = std::max({worst, du, dv});
            EXPECT_LE(du, 4e-16) << detail::simdTarget() << " direction " << i << " (" << dirs[i].x << ", "
                                 << dirs[i].y << ", " << dirs[i].z << ")";
            EXPECT_LE(dv, 4e-16) << detail::simdTarget() << " direction " << i << " (" << dirs[i].x << ", "
                                 << dirs[i].y << ", " << dirs[i].z << ")";
        }
        std::printf("[ simd ] lat-long locateRow (%s): max |duv| against toFace %.3g\n", detail::simdTarget(), worst);
    }
    useTarget(0);  // back to the CPU's own choice
}

// sampleRow = sample() bit for bit, with places from locateRow = locate() (lat-long places
// may differ in the last bits, so the lookups take the same places both ways).
TEST(SamplerRows, SampleRowEqualsSample) {
    const std::vector<Vec3d> dirs = testDirections(6000, 11);
    for (Format f : kAllFormats)
        for (Grid grid : {Grid::Cell, Grid::Node})
            for (int channels : {1, 3, 4})
                for (Filter filter : {Filter::Nearest, Filter::Bilinear, Filter::Bicubic}) {
                    const int size = f == Format::LatLong ? 32 : 16;
                    EnvMap map(f, size, channels, grid);
                    std::mt19937 rng(unsigned(size + channels));
                    std::uniform_real_distribution<float> val(-1, 4);
                    for (float& p : map.storage().pixels()) p = val(rng);
                    map.storage().pixels()[3] = std::nanf("");  // a non-finite texel, repaired below
                    for (bool repair : {false, true}) {
                        const EnvSampler s(map, filter, repair);
                        std::vector<FaceUV<double>> where(dirs.size());
                        for (std::size_t i = 0; i < dirs.size(); ++i) where[i] = s.locate(dirs[i]);
                        std::vector<float> row(dirs.size() * std::size_t(channels));
                        s.sampleRow(int(dirs.size()), dirs.data(), where.data(), row.data());
                        int mismatches = 0;
                        for (std::size_t i = 0; i < dirs.size(); ++i) {
                            float one[4];
                            s.sample(dirs[i], where[i], one);
                            for (int c = 0; c < channels; ++c) {
                                const float a = row[i * std::size_t(channels) + std::size_t(c)], b = one[c];
                                mismatches += !(a == b || (std::isnan(a) && std::isnan(b)));
                            }
                        }
                        EXPECT_EQ(mismatches, 0) << formatLabel(f) << " grid " << int(grid) << " channels " << channels
                                                 << " filter " << modeName(filter) << " repair " << repair;
                    }
                }
}

TEST(SamplerRows, LocateRowEqualsLocateForEveryFormat) {
    const std::vector<Vec3d> dirs = testDirections(3000, 13);
    for (Format f : kAllFormats) {
        const EnvMap map(f, 16, 3);
        const EnvSampler s(map, Filter::Bilinear);
        std::vector<FaceUV<double>> rows(dirs.size());
        s.locateRow(int(dirs.size()), dirs.data(), rows.data());
        for (std::size_t i = 0; i < dirs.size(); ++i) {
            const FaceUV<double> one = s.locate(dirs[i]);
            ASSERT_EQ(rows[i].face, one.face) << formatLabel(f) << " " << i;
            const double tol = f == Format::LatLong ? 4e-16 : 0.0;  // other formats: the same scalar code
            EXPECT_LE(std::abs(rows[i].u - one.u), tol) << formatLabel(f) << " " << i;
            EXPECT_LE(std::abs(rows[i].v - one.v), tol) << formatLabel(f) << " " << i;
        }
    }
}

// The SIMD bilinear kernel on every compiled instruction set, both grids, with and without
// its prefetch pass: the lookups it keeps are sample()'s floats, the ones it hands back are exactly those
// whose 2 x 2 texels leave the face, and it leaves their outputs alone.
TEST(SamplerRows, BilinearRowEqualsSampleOnEveryTarget) {
    const std::vector<Vec3d> dirs = testDirections(4000, 17);
    for (std::int64_t target : simdTargets()) {
        useTarget(target);
        for (Format f : {Format::LatLong, Format::Cube, Format::Octahedral})
            for (Grid grid : {Grid::Cell, Grid::Node})
            for (int channels : {1, 3, 4}) {
                const int size = f == Format::LatLong ? 32 : 16;
                EnvMap map(f, size, channels, grid);
                std::mt19937 rng(unsigned(size * channels));
                std::uniform_real_distribution<float> val(-1, 4);
                for (float& p : map.storage().pixels()) p = val(rng);
                map.storage().pixels()[std::size_t(5 * channels + 1)] = std::numeric_limits<float>::infinity();
                for (bool repair : {false, true})
                    for (bool prefetch : {false, true}) {
                        const EnvSampler s(map, Filter::Bilinear, repair);
                        std::vector<FaceUV<double>> where(dirs.size());
                        for (std::size_t i = 0; i < dirs.size(); ++i) where[i] = s.locate(dirs[i]);
                        const bool node = grid == Grid::Node;
                        detail::BilinearSource src;
                        src.data = map.face(0).data;
                        src.stride = map.face(0).rowStride;
                        src.width = map.faceWidth();
                        src.height = map.faceHeight();
                        src.channels = channels;
                        src.scaleX = node ? src.width - 1 : src.width;
                        src.scaleY = node ? src.height - 1 : src.height;
                        src.offset = node ? 0.0 : 0.5;
                        src.repair = repair;
                        src.prefetch = prefetch;
                        std::vector<float> out(dirs.size() * std::size_t(channels), -7.0f);
                        std::vector<int> rest(dirs.size());
                        const int others = detail::bilinearRow(src, int(dirs.size()), where.data(), out.data(), rest.data());
                        std::vector<bool> handedBack(dirs.size());
                        for (int j = 0; j < others; ++j) handedBack[std::size_t(rest[std::size_t(j)])] = true;
                        int mismatches = 0, wrongRest = 0;
                        for (std::size_t i = 0; i < dirs.size(); ++i) {
                            const double tx = gridToTexel(grid, where[i].u, size), ty = gridToTexel(grid, where[i].v, map.faceHeight());
                            const bool interior = tx >= 0 && tx < size - 1 && ty >= 0 && ty < map.faceHeight() - 1;
                            wrongRest += interior == handedBack[i];
                            float one[4];
                            s.sample(dirs[i], where[i], one);
                            for (int c = 0; c < channels; ++c) {
                                const float a = out[i * std::size_t(channels) + std::size_t(c)];
                                if (handedBack[i]) mismatches += a != -7.0f;
                                else mismatches += !(a == one[c] || (std::isnan(a) && std::isnan(one[c])));
                            }
                        }
                        EXPECT_GT(others, 0);
                        EXPECT_LT(others, int(dirs.size()) / 2);
                        EXPECT_EQ(wrongRest, 0) << detail::simdTarget() << " " << formatLabel(f) << " grid " << int(grid)
                                                << " channels " << channels;
                        EXPECT_EQ(mismatches, 0) << detail::simdTarget() << " " << formatLabel(f) << " grid " << int(grid)
                                                 << " channels " << channels << " repair " << repair << " prefetch "
                                                 << prefetch;
                    }
            }
    }
    useTarget(0);
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// normalizeRows is glm::normalize to the bit on every instruction set, the zero, huge and
// denormal vectors included.
TEST(SamplerRows, NormalizeRowsIsGlmNormalize) {
    std::vector<Vec3d> dirs = testDirections(3000, 19);
    for (Vec3d& d : dirs)  // the test's non-finite vectors stay as they are
        if (std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z)) d *= 0.37;
    for (std::int64_t target : simdTargets()) {
        useTarget(target);
        std::vector<Vec3d> rows = dirs;
        normalizeRows(int(rows.size()), rows.data());
        int mismatches = 0;
        for (std::size_t i = 0; i < dirs.size(); ++i) {
            const Vec3d one = glm::normalize(dirs[i]);
            for (int k = 0; k < 3; ++k) mismatches += !(sameBits(rows[i][k], one[k]) || (std::isnan(rows[i][k]) && std::isnan(one[k])));
        }
        EXPECT_EQ(mismatches, 0) << detail::simdTarget();
    }
    useTarget(0);
}

// The cube's row directions are toDirection's, to the bit, on every face.
TEST(SamplerRows, CubeRowsAreToDirection) {
    for (int width : {1, 7, 64}) {
        std::vector<double> u(static_cast<std::size_t>(width));
        for (int x = 0; x < width; ++x) u[std::size_t(x)] = gridCentre<double>(Grid::Cell, x, width);
        const cube::Mapping::Rows rows(u.data(), width);
        std::vector<Vec3d> out(u.size());
        for (int face = 0; face < 6; ++face)
            for (double v : {0.0, 0.5 / width, 0.5, 1.0 - 0.5 / width, 1.0}) {
                rows.directions(face, v, out.data());
                for (int x = 0; x < width; ++x) {
                    const Vec3d one = cube::toDirection(face, u[std::size_t(x)], v);
                    for (int k = 0; k < 3; ++k)
                        EXPECT_TRUE(sameBits(out[std::size_t(x)][k], one[k])) << "face " << face << " x " << x << " v " << v;
                }
            }
    }
}

}  // namespace
