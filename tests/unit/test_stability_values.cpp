// Stiff and extreme cases, texel values: extreme and non-finite texel values through every
// filter on the CPU and GPU (the --nan policies), and the area filter's energy totals over a
// 1e6:1 dynamic range. The cases are support/stability_cases.h; docs/stability.md tabulates
// them (`envmap-bench stability-report`).
#include "support/stability_cases.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace envmap {

using namespace stability;

// Legitimate extreme data (1e30, 1e-30, negative values: direction maps, differences) passes
// every filter unchanged: a constant map stays that constant, to a few float roundings.
TEST(StabilityValues, ConstantExtremeMapsStayConstantThroughEveryFilter) {
    for (float c : {1e30f, 1e-30f, -1.0f, -1e30f, -1e-30f, -3.5f})
        for (Format from : kFormats)
            for (Format to : kFormats)
                for (Filter filter : kFilters) {
                    const ValueResult r = constantThrough(from, to, filter, c, false);
                    EXPECT_TRUE(r.finite && r.signKept) << c << " " << toString(from) << " -> " << toString(to);
                    EXPECT_LE(r.maxRelDeviation, 4e-7) << c << " " << toString(from) << " -> " << toString(to) << " "
                                                       << toString(filter);
                }
}

// Found by these tests (fixed in f75e55b): the cube border's corner texel was (a + b + c) / 3
// in float, which overflowed above FLT_MAX / 3 (+Inf within a texel of every corner).
TEST(StabilityValues, NearOverflowConstantCubeStaysFiniteAtCorners) {
    const EnvMap m = constantMap(Format::Cube, 8, 1.7e38f);
    const EnvSampler s(m, Filter::Bilinear);
    float out;
    for (double a = 0.8; a <= 1.0; a += 0.001) {
        s.sample(Vec3d(1, a, -1), &out);
        EXPECT_EQ(out, 1.7e38f) << a;
    }
}

// The NaN/Inf policy is the same for every filter: Repair reads the bad texel as 0 (bit for bit
// the conversion of the source with a 0 there), Keep lets it reach only output texels whose
// filter footprint touches it, Error refuses. No filter spreads it further.
TEST(StabilityValues, NonFinitePolicyIsTheSameForEveryFilterAndNoFilterSpreadsIt) {
    for (float bad : {std::numeric_limits<float>::quiet_NaN(), INFINITY, -INFINITY})
        for (bool corner : {false, true})
            for (Format to : kFormats)
                for (Filter filter : kFilters) {
                    SCOPED_TRACE(std::to_string(bad) + (corner ? " at a corner" : " inside") + " -> " +
                                 std::string(toString(to)) + " " + std::string(toString(filter)));
                    const NanRun rep = nanRun(bad, corner, to, filter, NanPolicy::Repair, false);
                    EXPECT_EQ(rep.nonFinite, 0);
                    const NanRun zero = nanRun(0.0f, corner, to, filter, NanPolicy::Keep, false);
                    EXPECT_EQ(rep.out.storage().pixels(), zero.out.storage().pixels()) << "repair is not 'read as 0'";
                    const NanRun keep = nanRun(bad, corner, to, filter, NanPolicy::Keep, false);
                    EXPECT_GT(keep.nonFinite, 0) << "a kept value vanished";
                    EXPECT_LE(keep.maxAngle, spreadBound(filter, to)) << keep.nonFinite << " texels";
                    EXPECT_THROW(nanRun(bad, corner, to, filter, NanPolicy::Error, false), Error);
                }
}

#ifdef ENVMAP_HAS_GL
TEST(StabilityGpu, ExtremeValuesAndNonFinitePolicyMatchTheCpu) {
    if (!gpuAvailable()) GTEST_SKIP() << "no GPU context: " << gpuInfo().reason;
    for (float c : {1e30f, 1e-30f, -1e30f, -3.5f})
        for (Format from : kFormats)
            for (Format to : kFormats)
                for (Filter filter : {Filter::Nearest, Filter::Bilinear, Filter::Bicubic}) {
                    const ValueResult r = constantThrough(from, to, filter, c, true);
                    EXPECT_TRUE(r.finite && r.signKept) << c << " " << toString(from) << " -> " << toString(to);
                    EXPECT_LE(r.maxRelDeviation, 1e-6) << c << " " << toString(from) << " -> " << toString(to);
                }
    // Bicubic: GpuBicubicKeepsNonFiniteValuesLikeTheCpu.
    for (float bad : {std::numeric_limits<float>::quiet_NaN(), INFINITY})
        for (bool corner : {false, true})
            for (Format to : kFormats)
                for (Filter filter : {Filter::Nearest, Filter::Bilinear}) {
                    SCOPED_TRACE(std::to_string(bad) + (corner ? " at a corner" : " inside") + " -> " +
                                 std::string(toString(to)) + " " + std::string(toString(filter)));
                    EXPECT_EQ(nanRun(bad, corner, to, filter, NanPolicy::Repair, true).nonFinite, 0);
                    const NanRun g = nanRun(bad, corner, to, filter, NanPolicy::Keep, true);
                    const NanRun c = nanRun(bad, corner, to, filter, NanPolicy::Keep, false);
                    EXPECT_GT(g.nonFinite, 0);
                    EXPECT_LE(g.maxAngle, spreadBound(filter, to));
                    // Same texels, up to output texels whose footprint edge falls on the bad texel
                    // within float rounding (a weight exactly 0 on one side, tiny on the other).
                    EXPECT_LE(std::abs(g.nonFinite - c.nonFinite), 2 + c.nonFinite / 4)
                        << "GPU " << g.nonFinite << " vs CPU " << c.nonFinite;
                    EXPECT_THROW(nanRun(bad, corner, to, filter, NanPolicy::Error, true), Error);
                }
}

// Found by these tests (fixed in f75e55b): the GPU bicubic's anti-ringing clamp is
// min(max(s, lo), hi) and GLSL's min/max may return the non-NaN operand, so under --nan keep
// it dropped NaN (0 NaN outputs on llvmpipe against 11-49 on the CPU).
TEST(StabilityGpu, GpuBicubicKeepsNonFiniteValuesLikeTheCpu) {
    if (!gpuAvailable()) GTEST_SKIP() << "no GPU context: " << gpuInfo().reason;
    for (float bad : {std::numeric_limits<float>::quiet_NaN(), INFINITY})
        for (bool corner : {false, true})
            for (Format to : kFormats) {
                const NanRun g = nanRun(bad, corner, to, Filter::Bicubic, NanPolicy::Keep, true);
                const NanRun c = nanRun(bad, corner, to, Filter::Bicubic, NanPolicy::Keep, false);
                EXPECT_LE(std::abs(g.nonFinite - c.nonFinite), 2 + c.nonFinite / 4)
                    << toString(to) << (corner ? " corner" : " inside") << ": GPU " << g.nonFinite << " vs CPU " << c.nonFinite;
            }
}
#endif

// ---------------------------------------------------------------------------------------------
// Energy: the area filter's double accumulation keeps totals for a 1e6:1 dynamic range and
// for small and large outputs alike.

TEST(StabilityEnergy, MillionToOneRangeKeepsItsTotalAtSmallAndLargeSizes) {
    const EnvMap src = millionToOneSun();  // peak / background ~ 1e6
    const LD e0 = energyOf(src);
    ConvertOptions o;
    o.filter = Filter::Area;
    for (Format to : kFormats)
        for (int cubeSize : {4, 16, 128}) {
            o.to = to;
            o.size = defaultSize(Format::Cube, cubeSize, to);
            const LD e = energyOf(convert(src, o));
            EXPECT_NEAR(double(e / e0), 1.0, 2e-4) << toString(to) << " cube-equivalent " << cubeSize;
        }
}

}  // namespace envmap
