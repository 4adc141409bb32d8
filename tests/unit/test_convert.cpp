// CPU conversion (envmap/convert.h, envmap/sampler.h): accuracy against an analytic
// environment for every pair of formats and both point filters, seam continuity, determinism
// across thread counts, rotation, the NaN policy and extreme sizes.
#include "support/analytic_env.h"

#include <envmap/convert.h>
#include <envmap/error.h>
#include <envmap/mapping/cube.h>
#include <envmap/sampler.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

using namespace envmap;
using envmap::test::AnalyticEnv;
using envmap::test::makeAnalytic;

namespace {

constexpr auto kFormats = kAllFormats;  // every format of the registry

// Source and output sizes of about the same angular resolution (defaultSize's rule).
int sourceSize(Format f) { return defaultSize(Format::Cube, 128, f); }
int outputSize(Format f) { return defaultSize(Format::Cube, 48, f); }

// Directions near the sphere map's singular direction (-Z) are sampled by a ring of texels
// whose angular extent grows without bound; they are excluded inside this cone (degrees).
constexpr double kSphereRimConeDeg = 30.0;

struct ErrorStats {
    double maxRel = 0, meanRel = 0;
    long count = 0;
};

ErrorStats compare(const EnvMap& out, const AnalyticEnv& env, const Mat3d& rotation, bool excludeSphereRim) {
    ErrorStats s;
    const int fw = out.faceWidth(), fh = out.faceHeight();
    const double cosCone = std::cos(kSphereRimConeDeg * kPi<double> / 180.0);
    for (int f = 0; f < out.faceCount(); ++f)
        for (int y = 0; y < fh; ++y)
            for (int x = 0; x < fw; ++x) {
                if (!out.texelInDomain(f, x, y)) continue;
                const Vec3d d = faceToDirection(out.format(), f, gridCentre<double>(out.grid(), x, fw),
                                                gridCentre<double>(out.grid(), y, fh));
                const Vec3d srcDir = glm::transpose(rotation) * d;
                if (excludeSphereRim && glm::dot(srcDir, Vec3d(0, 0, -1)) > cosCone) continue;
                for (int k = 0; k < out.channels(); ++k) {
                    const double truth = env(srcDir, k);
                    const double rel = std::abs(out.face(f).at(x, y)[k] - truth) / std::abs(truth);
                    s.maxRel = std::max(s.maxRel, rel);
                    s.meanRel += rel;
                    ++s.count;
                }
            }
    s.meanRel /= double(std::max(1L, s.count));
    return s;
}

}  // namespace

// Every pair of formats, smooth analytic environment, point-sampled source.
// Bounds: bilinear reconstruction error is O(h^2 |f''|) and nearest O(h |f'|) for the source
// texel spacing h (about 0.7 degrees here, 0.012 rad, stretched up to ~4x at lat-long poles
// and sphere-map rims); with |f'| <= 0.6 and |f''| <= 1 on values >= 0.3 these give the
// bounds below with a margin of about 2.
TEST(Convert, EveryPairMatchesAnalyticEnvironment) {
    const AnalyticEnv env;  // smooth
    for (Format from : kFormats) {
        const EnvMap src = makeAnalytic(from, sourceSize(from), env);
        for (Format to : kFormats) {
            for (Filter filter : {Filter::Nearest, Filter::Bilinear}) {
                ConvertOptions o;
                o.to = to;
                o.size = outputSize(to);
                o.filter = filter;
                const EnvMap out = convert(src, o);
                const ErrorStats e = compare(out, env, Mat3d(1.0), from == Format::Sphere);
                const double bound = filter == Filter::Bilinear ? 1.5e-3 : 4e-2;
                // An octahedral source at this size rule (N = 256, 2/3 of the cube's texels) has
                // texels up to 1.5x coarser than the cube's along their long side (anisotropy
                // ~3 at the diamond's vertices) and kinks on its axes and diamond: measured
                // 3.8e-3 (equal-area -> sphere), 2.5e-3 (octahedral -> sphere); the mean stays
                // within the common bound. Tests/unit/test_octahedral.cpp compares the formats
                // at an equal texel budget.
                // An equi-angular cube source of the cube's size has its coarsest texels at
                // the corners, about pi/2 times the cube's there along both axes (the
                // price of its larger-than-the-cube's centre resolution): bilinear's h^2
                // error 2.5x the cube's, measured 2.2e-3 (eac -> octahedral).
                const double maxBound = filter == Filter::Bilinear && seamsOf(from) == Seams::OctahedralFold ? 8e-3
                                        : filter == Filter::Bilinear && from == Format::Eac                 ? 4e-3
                                                                                                             : bound;
                EXPECT_LT(e.maxRel, maxBound) << toString(from) << " -> " << toString(to) << " " << toString(filter);
                EXPECT_LT(e.meanRel, bound / 4) << toString(from) << " -> " << toString(to) << " " << toString(filter);
                EXPECT_GT(e.count, 0);
            }
        }
    }
}

// The small HDR lobe (peak 1e3, radius 3 degrees) keeps its place and height.
TEST(Convert, BrightLobeKeepsItsDirectionAndPeak) {
    AnalyticEnv env;
    env.lobePeak = 1000.0;
    // In the front hemisphere: behind the viewer a sphere map's texels grow to several
    // degrees (docs/sampling.md), too coarse to hold a 3-degree lobe's peak.
    env.lobeDir = glm::normalize(Vec3d(0.3, 0.55, 0.78));
    for (Format from : kFormats) {
        const EnvMap src = makeAnalytic(from, sourceSize(from), env);
        for (Format to : kFormats) {
            ConvertOptions o;
            o.to = to;
            o.size = outputSize(to);
            const EnvMap out = convert(src, o);
            float best = -1;
            Vec3d bestDir(0);
            for (int f = 0; f < out.faceCount(); ++f)
                for (int y = 0; y < out.faceHeight(); ++y)
                    for (int x = 0; x < out.faceWidth(); ++x) {
                        if (!out.texelInDomain(f, x, y)) continue;
                        const float v = out.face(f).at(x, y)[0];
                        if (v > best) {
                            best = v;
                            bestDir = faceToDirection(to, f, gridCentre<double>(out.grid(), x, out.faceWidth()),
                                                      gridCentre<double>(out.grid(), y, out.faceHeight()));
                        }
                    }
            const double angle = std::acos(std::min(1.0, glm::dot(bestDir, env.lobeDir))) * 180 / kPi<double>;
            EXPECT_LT(angle, 2.5) << toString(from) << " -> " << toString(to);  // ~1.5 output texels
            // Point sampling at a texel centre within ~1 degree of the centre of a 3-degree lobe.
            EXPECT_GT(best, 0.75 * env.lobePeak) << toString(from) << " -> " << toString(to);
            EXPECT_LT(best, 1.01 * env.lobePeak + 3.0) << toString(from) << " -> " << toString(to);
        }
    }
}

// A conversion to the source's own format, size and grid without rotation is a copy, with
// every filter: the texels inside the domain bit for bit; a disk format's texels outside it
// are filled as resampling fills them (point filters with Outside::Zero: 0; the area filter
// gives a texel whose footprint meets the disk that part's mean). Under NanPolicy::Repair a NaN texel becomes 0, under Keep
// it stays; another grid, size or a rotation resamples.
TEST(Convert, SameFormatSizeAndGridIsACopy) {
    const AnalyticEnv env;
    for (Format f : kFormats)
        for (Grid g : {Grid::Cell, Grid::Node})
            for (Filter filter : {Filter::Nearest, Filter::Bilinear, Filter::Bicubic, Filter::Area}) {
                EnvMap src = makeAnalytic(f, outputSize(f), env, 3, g);
                src.face(0).at(src.faceWidth() / 2, src.faceHeight() / 2)[1] = std::nanf("");
                ConvertOptions o;
                o.to = f;
                o.grid = g;
                o.filter = filter;
                o.outside = Outside::Zero;
                ConvertStats stats;
                const EnvMap out = convert(src, o, &stats);  // size 0: matched, the source's own
                EXPECT_TRUE(stats.copied) << toString(f);
                ASSERT_EQ(out.size(), src.size());
                ASSERT_EQ(out.grid(), g);
                for (int fc = 0; fc < src.faceCount(); ++fc)
                    for (int y = 0; y < src.faceHeight(); ++y)
                        for (int x = 0; x < src.faceWidth(); ++x)
                            for (int k = 0; k < 3; ++k) {
                                const float a = src.face(fc).at(x, y)[k], b = out.face(fc).at(x, y)[k];
                                const bool inside = src.texelInDomain(fc, x, y);
                                if (!inside && filter == Filter::Area) continue;  // the footprint's share of the disk
                                const float want = !inside ? 0.0f : std::isnan(a) ? 0.0f : a;
                                ASSERT_EQ(std::memcmp(&b, &want, sizeof b), 0)
                                    << toString(f) << " " << toString(g) << " " << toString(filter) << " face " << fc
                                    << " (" << x << ", " << y << ") " << a << " -> " << b;
                            }
                if (filter != Filter::Nearest) continue;
                o.nan = NanPolicy::Keep;
                EXPECT_TRUE(std::isnan(convert(src, o).face(0).at(src.faceWidth() / 2, src.faceHeight() / 2)[1]));
                o.nan = NanPolicy::Repair;
                o.outside = Outside::Extend;
                const EnvMap extended = convert(src, o, &stats);
                EXPECT_TRUE(stats.copied);
                for (int y = 0; y < src.faceHeight(); ++y)
                    for (int x = 0; x < src.faceWidth(); ++x)
                        if (!src.texelInDomain(0, x, y)) {
                            ASSERT_TRUE(std::isfinite(extended.face(0).at(x, y)[0]));
                        }
                o.grid = g == Grid::Cell ? Grid::Node : Grid::Cell;
                convert(src, o, &stats);
                EXPECT_FALSE(stats.copied) << "another grid";
                o.grid = g;
                o.rotation = rotationFromYawPitchRoll(1, 0, 0);
                convert(src, o, &stats);
                EXPECT_FALSE(stats.copied) << "a rotation";
            }
}

TEST(Convert, OutputIsBitIdenticalForAnyThreadCount) {
    AnalyticEnv env;
    env.lobePeak = 500;
    const EnvMap src = makeAnalytic(Format::LatLong, 256, env);
    for (Format to : kFormats) {
        ConvertOptions o;
        o.to = to;
        o.size = outputSize(to);
        o.threads = 1;
        const EnvMap ref = convert(src, o);
        for (int t : {2, 3, 7}) {
            o.threads = t;
            const EnvMap out = convert(src, o);
            ASSERT_EQ(ref.storage().pixels().size(), out.storage().pixels().size());
            EXPECT_EQ(0, std::memcmp(ref.storage().data(), out.storage().data(),
                                     ref.storage().pixels().size() * sizeof(float)))
                << toString(to) << " threads " << t;
        }
    }
}

// Bilinear lookups are continuous across cube edges and corners, the lat-long seam and
// poles, and the paraboloid seam. Along fine steps of great circles, the change per step is
// bounded by a Lipschitz constant L of the reconstruction; a seam would be a jump of the
// size of a texel difference in one step of 5e-5 rad, a slope far above L.
TEST(Convert, BilinearIsContinuousAcrossSeams) {
    const AnalyticEnv env;
    std::mt19937_64 rng(5);
    std::normal_distribution<double> n(0, 1);
    const double step = 5e-5;
    for (Format f : kFormats)
        for (Grid g : {Grid::Cell, Grid::Node}) {
            const EnvMap m = makeAnalytic(f, f == Format::LatLong ? 64 : 16, env, 3, g);
            const EnvSampler s(m, Filter::Bilinear);
            double worstSlope = 0;
            for (int path = 0; path < 24; ++path) {
                // A great circle through a random point; for the lat-long map every fourth
                // path goes over a pole, for the paraboloid through the seam z = 0.
                Vec3d a = glm::normalize(Vec3d(n(rng), n(rng), n(rng)));
                if (f == Format::LatLong && path % 4 == 0) a = Vec3d(0, 1, 0);
                Vec3d b = glm::normalize(glm::cross(a, Vec3d(n(rng), n(rng), n(rng))));
                if (f == Format::Sphere && path % 4 == 0) a = Vec3d(0, 0, -1);  // through the singular rim
                float prev[3], cur[3];
                bool first = true;
                for (double t = 0; t < 2 * kPi<double>; t += step) {
                    const Vec3d d = std::cos(t) * a + std::sin(t) * b;
                    s.sample(d, cur);
                    if (!first)
                        for (int k = 0; k < 3; ++k) worstSlope = std::max(worstSlope, std::abs(cur[k] - prev[k]) / step);
                    std::memcpy(prev, cur, sizeof prev);
                    first = false;
                }
            }
            // |grad f| <= ~1 per radian for the smooth environment. Bilinear on a coarse grid
            // steepens it near poles and rims, where a path close to the singular point sweeps
            // many texels (slopes ~10 are seen there); a seam would be a jump of a texel
            // difference (~0.05 here) in one 5e-5 rad step, a slope of ~1000.
            EXPECT_LT(worstSlope, 50.0) << toString(f) << " " << toString(g);
        }
}

TEST(Convert, RotationRotatesTheEnvironment) {
    const AnalyticEnv env;
    const EnvMap src = makeAnalytic(Format::Cube, 128, env);
    ConvertOptions o;
    o.to = Format::LatLong;
    o.size = 256;
    o.rotation = rotationFromYawPitchRoll(90, 20, -10);
    const EnvMap out = convert(src, o);
    const ErrorStats e = compare(out, env, o.rotation, false);
    EXPECT_LT(e.maxRel, 1.5e-3);
    // yaw 90 about +Y takes +Z to +X.
    const Vec3d z = rotationFromYawPitchRoll(90, 0, 0) * Vec3d(0, 0, 1);
    EXPECT_NEAR(z.x, 1.0, 1e-15);
    EXPECT_NEAR(z.z, 0.0, 1e-15);
}

TEST(Convert, NanPolicyIsAppliedAndCounted) {
    const AnalyticEnv env;
    EnvMap src = makeAnalytic(Format::Cube, 32, env);
    src.face(cube::PosZ).at(10, 10)[1] = std::nanf("");
    src.face(cube::NegY).at(3, 4)[0] = INFINITY;
    ConvertOptions o;
    o.to = Format::LatLong;
    o.size = 128;
    ConvertStats stats;
    const EnvMap repaired = convert(src, o, &stats);
    EXPECT_EQ(countNonFinite(src.storage()), 2);
    for (float v : repaired.storage().pixels()) ASSERT_TRUE(std::isfinite(v));

    o.nan = NanPolicy::Error;
    try {
        convert(src, o);
        FAIL() << "expected Error(Numeric)";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::Numeric);
        EXPECT_NE(std::string(e.what()).find("2 NaN/Inf"), std::string::npos);
    }

    o.nan = NanPolicy::Keep;
    const EnvMap kept = convert(src, o);
    long nonFinite = 0;
    for (float v : kept.storage().pixels()) nonFinite += !std::isfinite(v);
    // A kept NaN reaches only the output texels whose bilinear footprint touches it: with
    // 128x64 output over 32^2 faces, a few texels per bad source texel, never the whole map.
    EXPECT_GT(nonFinite, 0);
    EXPECT_LT(nonFinite, 40);
}

TEST(Convert, TinyAndAbsurdSizes) {
    const AnalyticEnv env;
    for (Format from : kFormats) {
        const EnvMap src = makeAnalytic(from, from == Format::LatLong ? 2 : 1, env);
        for (Format to : kFormats) {
            ConvertOptions o;
            o.to = to;
            o.size = to == Format::LatLong ? 2 : 1;
            const EnvMap out = convert(src, o);
            for (float v : out.storage().pixels()) {
                EXPECT_TRUE(std::isfinite(v));
                EXPECT_GT(v, 0.0f);
            }
        }
    }
    ConvertOptions o;
    o.to = Format::Cube;
    o.size = 1 << 30;  // 6 * 2^60 texels: refused before any allocation
    const EnvMap src = makeAnalytic(Format::Cube, 4, env);
    try {
        convert(src, o);
        FAIL() << "expected Error(Usage)";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::Usage);
    }
    EXPECT_THROW(EnvMap(Format::LatLong, 7, 3), Error);  // odd lat-long width
    EXPECT_THROW(EnvMap(Format::Cube, 0, 3), Error);
    EXPECT_THROW(EnvMap(Format::Cube, 8, 5), Error);     // 5 channels
}

TEST(Convert, DefaultSizesKeepResolution) {
    EXPECT_EQ(defaultSize(Format::LatLong, 1024, Format::Cube), 256);
    EXPECT_EQ(defaultSize(Format::Cube, 256, Format::LatLong), 1024);
    EXPECT_EQ(defaultSize(Format::Cube, 256, Format::Sphere), 512);
    EXPECT_EQ(defaultSize(Format::Paraboloid, 512, Format::Cube), 256);
    EXPECT_EQ(defaultSize(Format::Cube, 1, Format::LatLong), 4);
}
