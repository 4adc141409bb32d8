// Statistics and maps of analyze.h: consistency with the per-texel functions, determinism
// across thread counts, the median, histograms and texel budgets.
#include <envmap/analyze.h>
#include <envmap/error.h>

#include "solid_angle_accuracy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

using namespace envmap;

namespace {

constexpr double kPiD = kPi<double>;
constexpr auto kFormats = kAllFormats;  // every format of the registry

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST(Analyze, StatisticsMatchAPlainScanOfEveryTexel) {
    for (Format f : kFormats)
        for (Grid g : {Grid::Cell, Grid::Node})
            for (int n : {6, 37, 64}) {
                if (f == Format::LatLong && n % 2) continue;
                const FaceDims d = faceDims(f, n);
                long double total = 0, insideSum = 0;
                double mn = 1e300, mx = 0, amax = 0, ang = 0;
                std::int64_t inside = 0, partial = 0, outside = 0;
                std::vector<float> aniso;
                for (int face = 0; face < faceCount(f); ++face)
                    for (int y = 0; y < d.height; ++y)
                        for (int x = 0; x < d.width; ++x) {
                            const double s = texelSolidAngle(f, g, n, face, x, y);
                            total += s;
                            const DiskCoverage c = texelCoverage(f, g, n, x, y);
                            if (c == DiskCoverage::Outside) { ++outside; continue; }
                            const TexelDistortion t = texelDistortion(f, g, n, face, x, y);
                            ang = std::max(ang, t.angularSize);
                            if (c == DiskCoverage::Partial) { ++partial; continue; }
                            ++inside;
                            insideSum += s;
                            mn = std::min(mn, s);
                            mx = std::max(mx, s);
                            amax = std::max(amax, t.anisotropyCentre);
                            aniso.push_back(float(t.anisotropyCentre));
                        }
                const SamplingStats st = analyzeSampling(f, n, g);
                const std::string what = std::string(toString(f)) + " " + std::string(toString(g)) + " " + std::to_string(n);
                EXPECT_EQ(st.texels, std::int64_t(d.width) * d.height * faceCount(f)) << what;
                EXPECT_EQ(st.insideTexels, inside) << what;
                EXPECT_EQ(st.partialTexels, partial) << what;
                EXPECT_EQ(st.usedTexels, inside + partial) << what;
                EXPECT_DOUBLE_EQ(st.unusedFraction, double(outside) / double(st.texels)) << what;
                EXPECT_NEAR(st.totalSolidAngle, 4 * kPiD, 1e-13) << what;
                EXPECT_NEAR(double(total), 4 * kPiD, 1e-12) << what;
                EXPECT_EQ(st.minSolidAngle, mn) << what;
                EXPECT_EQ(st.maxSolidAngle, mx) << what;
                EXPECT_NEAR(st.meanSolidAngle, double(insideSum / inside), 1e-15 * mx) << what;
                EXPECT_EQ(st.anisotropyMax, amax) << what;
                EXPECT_EQ(st.maxAngularSize, ang) << what;
                std::sort(aniso.begin(), aniso.end());
                EXPECT_EQ(st.anisotropyMedian, double(aniso[(aniso.size() - 1) / 2])) << what;  // lower median
            }
}

TEST(Analyze, SameBitsForAnyThreadCount) {
    for (Format f : kFormats) {
        AnalyzeOptions o;
        o.histogramBins = 16;
        o.threads = 1;
        const SamplingStats a = analyzeSampling(f, 300, Grid::Cell, o);
        for (int t : {2, 3, 8}) {
            o.threads = t;
            const SamplingStats b = analyzeSampling(f, 300, Grid::Cell, o);
            EXPECT_TRUE(sameBits(a.totalSolidAngle, b.totalSolidAngle));
            EXPECT_TRUE(sameBits(a.meanSolidAngle, b.meanSolidAngle));
            EXPECT_TRUE(sameBits(a.cv, b.cv));
            EXPECT_TRUE(sameBits(a.anisotropyMedian, b.anisotropyMedian));
            EXPECT_TRUE(sameBits(a.maxAngularSize, b.maxAngularSize));
            EXPECT_EQ(a.solidAngleHistogram.counts, b.solidAngleHistogram.counts);
            EXPECT_EQ(a.anisotropyHistogram.counts, b.anisotropyHistogram.counts);
        }
        const EnvMap m1 = samplingMap(f, 64, Grid::Cell, SamplingQuantity::SolidAngle, 1);
        const EnvMap m3 = samplingMap(f, 64, Grid::Cell, SamplingQuantity::SolidAngle, 3);
        EXPECT_EQ(m1.storage().pixels(), m3.storage().pixels());
    }
}

TEST(Analyze, KnownValuesOfEachFormat) {
    // Sphere map: equal-area, so every texel wholly inside is the same: ratio 1, cv 0.
    const SamplingStats s = analyzeSampling(Format::Sphere, 512, Grid::Cell);
    EXPECT_EQ(s.ratioMaxMin, 1.0);
    EXPECT_LT(s.cv, 1e-14);
    EXPECT_NEAR(s.meanSolidAngle, 16.0 / (512.0 * 512.0), 1e-20);
    // Disk formats leave 1 - pi/4 of the square unused (up to the rim texels, O(1/n)).
    EXPECT_NEAR(s.unusedFraction, 1 - kPiD / 4, 4.0 / 512);
    EXPECT_TRUE(std::isinf(s.anisotropyMaxInTexel));
    // Paraboloid: conformal.
    const SamplingStats p = analyzeSampling(Format::Paraboloid, 512, Grid::Cell);
    EXPECT_EQ(p.anisotropyMax, 1.0);
    EXPECT_EQ(p.anisotropyMedian, 1.0);
    EXPECT_EQ(p.unusedFraction, s.unusedFraction);
    // Cube: anisotropy at most sqrt(3); no texel unused.
    const SamplingStats c = analyzeSampling(Format::Cube, 512, Grid::Cell);
    EXPECT_LT(c.anisotropyMax, std::sqrt(3.0));
    EXPECT_NEAR(c.anisotropyMaxInTexel, std::sqrt(3.0), 1e-15);
    EXPECT_EQ(c.unusedFraction, 0.0);
    // Efficiency in solid angle of each format tends to its closed form: the coarsest texel
    // is the density's maximum over the mean: cube pi/6, lat-long 2/pi, sphere pi/4, paraboloid pi/8.
    EXPECT_NEAR(c.efficiencySolidAngle, kPiD / 6, 2e-3);
    EXPECT_NEAR(analyzeSampling(Format::LatLong, 1024, Grid::Cell).efficiencySolidAngle, 2 / kPiD, 2e-3);
    EXPECT_NEAR(s.efficiencySolidAngle, kPiD / 4, 1e-12);
    EXPECT_NEAR(p.efficiencySolidAngle, kPiD / 8, 2e-3);
}

TEST(Analyze, HistogramsCountTheTexelsInside) {
    AnalyzeOptions o;
    o.histogramBins = 40;
    for (Format f : kFormats) {
        const SamplingStats s = analyzeSampling(f, 128, Grid::Cell, o);
        double a = 0, b = 0;
        for (double c : s.solidAngleHistogram.counts) a += c;
        for (double c : s.anisotropyHistogram.counts) b += c;
        EXPECT_EQ(a, double(s.insideTexels));
        EXPECT_EQ(b, double(s.insideTexels));
    }
}

TEST(Analyze, SizeForBudget) {
    for (Format f : kFormats)
        for (std::int64_t budget : {1LL, 2LL, 5LL, 6LL, 100LL, 1000000LL, 6LL * 4096 * 4096}) {
            const int n = sizeForBudget(f, budget);
            if (n == 0) {
                EXPECT_GT(texelCount(f, f == Format::LatLong ? 2 : 1), budget);
                continue;
            }
            EXPECT_LE(texelCount(f, n), budget);
            EXPECT_GT(texelCount(f, n + (f == Format::LatLong ? 2 : 1)), budget);
        }
    EXPECT_EQ(sizeForBudget(Format::Cube, 6LL * 512 * 512), 512);
    EXPECT_EQ(sizeForBudget(Format::LatLong, 2048LL * 1024), 2048);
}

TEST(Analyze, MapsHoldThePerTexelValues) {
    for (Format f : kFormats) {
        const int n = 32;
        const EnvMap sa = samplingMap(f, n, Grid::Cell, SamplingQuantity::SolidAngle);
        const EnvMap an = samplingMap(f, n, Grid::Cell, SamplingQuantity::Anisotropy);
        ASSERT_EQ(sa.format(), f);
        ASSERT_EQ(sa.channels(), 1);
        double sum = 0;
        for (int face = 0; face < sa.faceCount(); ++face)
            for (int y = 0; y < sa.faceHeight(); ++y)
                for (int x = 0; x < sa.faceWidth(); ++x) {
                    const float v = *sa.face(face).at(x, y);
                    EXPECT_EQ(v, float(texelSolidAngle(f, Grid::Cell, n, face, x, y)));
                    sum += v;
                    const float a = *an.face(face).at(x, y);
                    // 0 where the centre is outside the domain (some texels the rim cuts)
                    const DiskCoverage c = texelCoverage(f, Grid::Cell, n, x, y);
                    if (c == DiskCoverage::Outside) {
                        EXPECT_EQ(a, 0.0f);
                    } else if (c == DiskCoverage::Inside) {
                        EXPECT_GE(a, 1.0f);
                    } else {
                        EXPECT_TRUE(a == 0.0f || a >= 1.0f);
                    }
                }
        EXPECT_NEAR(sum, 4 * kPiD, 1e-5);
    }
}

TEST(Analyze, RefusesInvalidSizes) {
    EXPECT_THROW(analyzeSampling(Format::LatLong, 7, Grid::Cell), Error);
    EXPECT_THROW(analyzeSampling(Format::Cube, 0, Grid::Cell), Error);
    EXPECT_THROW(measureSolidAngleAccuracy(Format::Sphere, Grid::Cell, -3), Error);
}
