// The row paths of EnvSampler (locateRow, sampleRow) against the one-at-a-time calls they
// stand for: locateRow's SIMD lat-long places within a few ulps of latlong::toFace on
// ordinary and special vectors (seam, poles, zero, denormal, huge, non-finite), and
// sampleRow's results the same floats as sample() for every format, point filter, channel
// count and grid, on directions that reach every face edge, seam and pole.
#include "support/analytic_env.h"
#include "simd/rows.h"

#include <envmap/filter.h>
#include <envmap/formats.h>
#include <envmap/modes.h>
#include <envmap/mapping/latlong.h>
#include <envmap/sampler.h>

#include <gtest/gtest.h>

#if ENVMAP_HAS_HWY
#include <hwy/targets.h>
#endif

#include <cmath>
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

}  // namespace
