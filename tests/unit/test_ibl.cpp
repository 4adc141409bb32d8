// Prefiltered image-based lighting (envmap/ibl.h): the white furnace at every roughness and
// for irradiance and SH, SH of known functions against their analytic coefficients, the
// exact lobe of one bright texel against GGX, the fast chain against the exact one, seams
// at every level, a small bright sun (no fireflies, no energy lost), the DFG table against
// an independent quadrature, and the mip-mapped KTX2 and OpenEXR files of a chain.
#include "support/analytic_env.h"
#include "support/ibl_maps.h"
#include "support/cli_run.h"

#include "ibl/ibl_internal.h"

#include <envmap/convert.h>
#include <envmap/formats.h>
#include <envmap/ibl.h>
#include <envmap/io.h>
#include <envmap/mapping/cube.h>

#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfStringAttribute.h>
#include <ImfTiledInputFile.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

using namespace envmap;
using envmap::test::constantMap;
using envmap::test::maxRelativeDeviation;
using envmap::test::seamRatio;
using envmap::test::smallBrightSun;

namespace {

// ∫ channel `k` over the sphere with the exact texel solid angles of a cell-grid cube.
double integral(const EnvMap& cube, int k = 0) {
    const int n = cube.faceWidth();
    double s = 0;
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) s += cube.face(f).at(x, y)[k] * cube::texelSolidAngle(Grid::Cell, n, x, y);
    return s;
}

// The RMS of each interior texel minus the mean of its four neighbours, over the RMS of the
// map: how rough a map is from texel to texel (a firefly is a texel far from its neighbours).
double roughnessOfTexels(const EnvMap& cube) {
    const int n = cube.faceWidth();
    double lap = 0, sum = 0;
    for (int f = 0; f < 6; ++f)
        for (int y = 1; y + 1 < n; ++y)
            for (int x = 1; x + 1 < n; ++x)
                for (int k = 0; k < 3; ++k) {
                    const auto v = [&](int i, int j) { return double(cube.face(f).at(i, j)[k]); };
                    const double d = v(x, y) - 0.25 * (v(x - 1, y) + v(x + 1, y) + v(x, y - 1) + v(x, y + 1));
                    lap += d * d;
                    sum += v(x, y) * v(x, y);
                }
    return std::sqrt(lap / std::max(sum, 1e-300));
}

// ∫ D(h) (n.l)+ dl over texel (x, y) of face f of an n x n cube, by a 16 x 16 rule on the
// cube's solid-angle density scaled to the exact solid angle.
double lobeOverTexel(double alpha, const Vec3d& nrm, int f, int x, int y, int n) {
    const int k = 16;
    double w = 0, density = 0;
    for (int j = 0; j < k; ++j)
        for (int i = 0; i < k; ++i) {
            const double u = (x + (i + 0.5) / k) / n, v = (y + (j + 0.5) / k) / n;
            const double rho = cube::Mapping::solidAngleDensity(u, v);
            w += rho * ibl::lobeWeight(alpha, glm::dot(nrm, cube::toDirection(f, u, v)));
            density += rho;
        }
    return w / density * cube::texelSolidAngle(Grid::Cell, n, x, y);
}

SpecularOptions smallChain(PrefilterMethod method) {
    SpecularOptions o;
    o.size = 32;
    o.levels = 4;  // roughness 0, 1/3, 2/3, 1 on faces of 32, 16, 8, 4
    o.method = method;
    return o;
}

}  // namespace

// ---- white furnace ------------------------------------------------------------------------

TEST(Ibl, WhiteFurnaceSpecularEveryLevelBothMethods) {
    const EnvMap src = constantMap(Format::LatLong, 128, 0.7f);
    for (PrefilterMethod method : {PrefilterMethod::Exact, PrefilterMethod::Importance}) {
        const SpecularChain chain = prefilterSpecular(src, smallChain(method));
        ASSERT_EQ(chain.levels.size(), 4u);
        for (std::size_t l = 0; l < chain.levels.size(); ++l)
            EXPECT_LT(maxRelativeDeviation(chain.levels[l], 0.7), 5e-4)
                << modeName(method) << " level " << l << " roughness " << chain.info[l].roughness;
    }
}

TEST(Ibl, WhiteFurnaceIrradianceExactAndFromShEveryFormat) {
    IrradianceOptions o;
    o.size = 16;
    o.sourceSize = 16;
    EXPECT_LT(maxRelativeDeviation(irradianceCube(constantMap(Format::Cube, 16, 2.5f), o), 2.5), 5e-4);
    for (Format f : kAllFormats) {
        const EnvMap src = constantMap(f, 128, 2.5f);
        EXPECT_LT(maxRelativeDeviation(irradianceCubeFromSh(projectSh(src), 16), 2.5), 5e-4) << toString(f);
    }
}

// ---- spherical harmonics ------------------------------------------------------------------

TEST(Ibl, ShOfConstantIsExactToRounding) {
    // Every other coefficient vanishes by the cube's symmetries (mirror texels have equal solid
    // angles; x^2, y^2, z^2 sum alike), L00 = L sqrt(4 pi): only rounding remains.
    const ShCoefficients sh = projectSh(constantMap(Format::Cube, 64, 1.0f));
    EXPECT_NEAR(sh.c[0].x, std::sqrt(4.0 * kPi<double>), 1e-12);
    for (int i = 1; i < 9; ++i) EXPECT_NEAR(sh.c[std::size_t(i)].y, 0.0, 1e-12) << i;
    // And the solid angles of every format add up to 4 pi to rounding.
    for (Format f : kAllFormats)
        EXPECT_NEAR(projectSh(constantMap(f, 64, 1.0f)).c[0].x, std::sqrt(4.0 * kPi<double>), 1e-11) << toString(f);
}

TEST(Ibl, ShOfCosineLobeAgainstAnalyticCoefficients) {
    // L = max(0, z): L00 = sqrt(pi) / 2, L10 = sqrt(pi / 3), L20 = sqrt(5 pi) / 8, the others 0
    // (odd in x or y). The map holds the lobe at its texel centres, and the projection is
    // that of the piecewise-constant function the texels define, which differs from the lobe
    // by second order in the texel width (the kink z = 0 lies on texel edges): the error falls
    // as 1 / n^2, which the two sizes check. The lobe itself projects exactly (above).
    auto lobeMap = [](int n) {
        EnvMap m(Format::Cube, n, 3);
        for (int f = 0; f < 6; ++f)
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) {
                    const Vec3d d = cube::toDirection(f, (x + 0.5) / n, (y + 0.5) / n);
                    std::fill_n(m.face(f).at(x, y), 3, float(std::max(0.0, d.z)));
                }
        return m;
    };
    const double truth[9] = {std::sqrt(kPi<double>) / 2, 0, std::sqrt(kPi<double> / 3), 0, 0, 0,
                             std::sqrt(5 * kPi<double>) / 8, 0, 0};
    double err[2] = {0, 0};
    const int sizes[2] = {128, 256};
    for (int s = 0; s < 2; ++s) {
        const ShCoefficients sh = projectSh(lobeMap(sizes[s]));
        for (int i = 0; i < 9; ++i) {
            err[s] = std::max(err[s], std::abs(sh.c[std::size_t(i)].x - truth[i]));
            // Odd coefficients cancel by symmetry, to rounding.
            if (truth[i] == 0) {
                EXPECT_NEAR(sh.c[std::size_t(i)].x, 0.0, 1e-7) << i;
            }
        }
    }
    EXPECT_LT(err[1], 2e-5);
    EXPECT_NEAR(err[0] / err[1], 4.0, 0.5);  // second order: halving the texels quarters the error
}

TEST(Ibl, ShOfAnalyticFunctionsIsExactToRounding) {
    // The Gauss rule on each hemisphere is exact for polynomials per hemisphere: a constant,
    // the clamped cosine max(0, z) and every basis function project to their coefficients to
    // rounding (the basis is orthonormal).
    const double sqrtPi = std::sqrt(kPi<double>);
    const ShCoefficients one = projectSh([](const Vec3d&) { return Vec3d(1.0); }, 8);
    EXPECT_NEAR(one.c[0].x, std::sqrt(4.0 * kPi<double>), 1e-14);
    for (int i = 1; i < 9; ++i) EXPECT_NEAR(one.c[std::size_t(i)].x, 0.0, 1e-14) << i;
    const ShCoefficients lobe = projectSh([](const Vec3d& d) { return Vec3d(std::max(0.0, d.z)); }, 8);
    const double truth[9] = {sqrtPi / 2, 0, std::sqrt(kPi<double> / 3), 0, 0, 0, std::sqrt(5 * kPi<double>) / 8, 0, 0};
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(lobe.c[std::size_t(i)].x, truth[i], 1e-14) << i;
    for (int j = 0; j < 9; ++j) {
        const ShCoefficients c = projectSh([j](const Vec3d& d) { return Vec3d(shBasis(d)[std::size_t(j)]); }, 4);
        for (int i = 0; i < 9; ++i) EXPECT_NEAR(c.c[std::size_t(i)].x, i == j ? 1.0 : 0.0, 1e-14) << i << " of " << j;
    }
    // Too few nodes for a degree-4 product is not exact: the rule's stated bound is tight.
    const ShCoefficients coarse = projectSh([](const Vec3d& d) { return Vec3d(d.z * d.z); }, 2);
    EXPECT_GT(std::abs(coarse.c[6].x - projectSh([](const Vec3d& d) { return Vec3d(d.z * d.z); }, 8).c[6].x), 1e-6);
    EXPECT_THROW(projectSh([](const Vec3d&) { return Vec3d(1.0); }, 1), Error);
}

TEST(Ibl, ShOfAMapIsThatOfThePiecewiseConstantFunctionOfItsTexels) {
    // A map and its 2 x 2 nearest enlargement define the same function on the sphere (child
    // texels tile their parent's footprint), so their coefficients agree up to the error of
    // the per-texel Gauss rule, of order (texel width)^6 where the format's direction and
    // density are smooth over a texel: rounding for the cube faces at 32 texels, 3e-8 for a
    // lat-long 32 x 16 (11-degree texels), falling 64-fold per halving. Across
    // the octahedral folds and the disk formats' rims the rule sees a kink inside the texel
    // and its error is larger (measured 4e-6 to 5e-4 here; the bounds state them). A midpoint
    // rule (value times y_lm at the centre times the solid angle) differs by order width^2.
    auto maxDifference = [](Format f, int size) {
        const EnvMap small = makeAnalytic(f, size, AnalyticEnv{});
        EnvMap big(f, 2 * small.size(), small.channels());
        EXPECT_EQ(big.faceWidth(), 2 * small.faceWidth());
        EXPECT_EQ(big.faceHeight(), 2 * small.faceHeight());
        for (int face = 0; face < small.faceCount(); ++face)
            for (int y = 0; y < big.faceHeight(); ++y)
                for (int x = 0; x < big.faceWidth(); ++x)
                    std::copy_n(small.face(face).at(x / 2, y / 2), small.channels(), big.face(face).at(x, y));
        const ShCoefficients a = projectSh(small), b = projectSh(big);
        double diff = 0;
        for (int i = 0; i < 9; ++i) diff = std::max(diff, std::abs(a.c[std::size_t(i)].x - b.c[std::size_t(i)].x));
        return diff;
    };
    for (Format f : kAllFormats) {
        const double bound = f == Format::Cube || f == Format::Eac ? 1e-11
                             : f == Format::LatLong              ? 1e-7
                             : f == Format::Sphere               ? 1e-3
                                                                 : 5e-5;
        EXPECT_LT(maxDifference(f, 32), bound) << toString(f);
    }
    // Sixth order: halving the lat-long's texels divides the difference by about 64.
    EXPECT_GT(maxDifference(Format::LatLong, 32) / maxDifference(Format::LatLong, 64), 40.0);
}

TEST(Ibl, ShIrradianceMatchesExactIrradianceForSmoothMaps) {
    // A smooth map (degree <= 2 polynomial of the direction) lies in the span of the nine
    // functions: SH irradiance is then exact up to the quadratures.
    const AnalyticEnv env;
    const EnvMap src = makeAnalytic(Format::LatLong, 256, env);
    IrradianceOptions o;
    o.size = 16;
    o.sourceSize = 32;
    const EnvMap exact = irradianceCube(src, o);
    const EnvMap fromSh = irradianceCubeFromSh(projectSh(src), 16);
    EXPECT_LT(relativeRmse(fromSh, exact), 2e-3);
    // Windowing flattens the bands: less like the truth, never negative for a positive map.
    const EnvMap hann = irradianceCubeFromSh(windowSh(projectSh(src), ShWindow::Hann), 16);
    EXPECT_GT(relativeRmse(hann, exact), relativeRmse(fromSh, exact));
    const std::array<double, 3> w = shWindowFactors(ShWindow::Lanczos);
    EXPECT_NEAR(w[1], std::sin(kPi<double> / 3) / (kPi<double> / 3), 1e-15);
}

// ---- specular -----------------------------------------------------------------------------

TEST(Ibl, ExactLobeOfOneBrightTexelIsTheGgxLobe) {
    const int n = 32;
    EnvMap src(Format::Cube, n, 3);
    const int bx = 13, by = 18;  // a texel of +Z off its centre
    std::fill_n(src.face(cube::PosZ).at(bx, by), 3, 1000.0f);
    const Vec3d d0 = cube::toDirection(cube::PosZ, (bx + 0.5) / n, (by + 0.5) / n);
    const SpecularChain chain = prefilterSpecular(src, smallChain(PrefilterMethod::Exact));
    for (std::size_t l = 1; l < chain.levels.size(); ++l) {
        const SpecularLevel& s = chain.info[l];
        // The kept lobe's energy: the normaliser every texel divides by.
        const double kept = ibl::lobeEnergy(s.alpha, s.cutoffAngle);
        const EnvMap& m = chain.levels[l];
        const int size = m.faceWidth();
        double worst = 0, peak = 0;
        int compared = 0;
        for (int f = 0; f < 6; ++f)
            for (int y = 0; y < size; ++y)
                for (int x = 0; x < size; ++x) {
                    const Vec3d nrm = cube::toDirection(f, (x + 0.5) / size, (y + 0.5) / size);
                    const double c = glm::dot(nrm, d0);
                    if (c <= std::cos(s.cutoffAngle)) continue;
                    const double expected = 1000.0 * lobeOverTexel(s.alpha, nrm, cube::PosZ, bx, by, n) / kept;
                    peak = std::max(peak, expected);
                    if (expected < 1e-2 * peak) continue;
                    worst = std::max(worst, std::abs(m.face(f).at(x, y)[0] / expected - 1.0));
                    ++compared;
                }
        EXPECT_GT(compared, 4) << "level " << l;
        EXPECT_LT(worst, 0.02) << "level " << l << " alpha " << s.alpha;
        EXPECT_GT(s.droppedEnergy, 0.0);
        EXPECT_LT(s.droppedEnergy, 1.01e-3);
    }
}

TEST(Ibl, LobeEnergyAndCutoff) {
    // alpha = 1: D = 1 / pi, ∫ (n.l)+ / pi dl = 1.
    EXPECT_NEAR(ibl::lobeEnergy(1.0, kPi<double> / 2), 1.0, 1e-12);
    // alpha -> 0: ∫ D (n.h) dh = 1, dl = 4 (n.h) dh, n.l = 2 (n.h)^2 - 1 -> 4, less
    // 8 E[sin^2 theta_h] ~ 8 alpha^2 ln(1 / alpha^2) (GGX's tail).
    EXPECT_NEAR(ibl::lobeEnergy(1e-3, kPi<double> / 2), 4.0 - 8e-6 * std::log(1e6), 2e-5);
    EXPECT_NEAR(ibl::lobeEnergy(1e-4, kPi<double> / 2), 4.0 - 8e-8 * std::log(1e8), 3e-7);
    for (double alpha : {0.01, 0.1, 0.5}) {
        const double theta = ibl::lobeCutoffAngle(alpha, 1e-2);
        EXPECT_NEAR(1.0 - ibl::lobeEnergy(alpha, theta) / ibl::lobeEnergy(alpha, kPi<double> / 2), 1e-2, 1e-9) << alpha;
    }
}

TEST(Ibl, FastAgainstExactWithinStatedBounds) {
    // Relative RMSE of filtered importance sampling (lod bias 1) against the exact sum, per
    // level, on the smooth analytic map with a 3-degree lobe, with 64 and 256 samples (the
    // rough levels take more: SpecularLevel::samples). Bounds: measured (docs/ibl.md) plus
    // a margin.
    AnalyticEnv env;
    env.lobePeak = 50.0;
    const EnvMap src = makeAnalytic(Format::LatLong, 256, env);
    const SpecularChain exact = prefilterSpecular(src, smallChain(PrefilterMethod::Exact));
    SpecularOptions o = smallChain(PrefilterMethod::Importance);
    o.samples = 64;
    const SpecularChain fast = prefilterSpecular(src, o);
    o.samples = 256;
    const SpecularChain fast256 = prefilterSpecular(src, o);
    EXPECT_EQ(relativeRmse(fast.levels[0], exact.levels[0]), 0.0);  // the mirror level is the same resampling
    for (std::size_t l = 1; l < exact.levels.size(); ++l) {
        const double e64 = relativeRmse(fast.levels[l], exact.levels[l]);
        const double e256 = relativeRmse(fast256.levels[l], exact.levels[l]);
        EXPECT_LT(e64, 0.01) << "level " << l;
        EXPECT_LT(e256, 0.008) << "level " << l;
        EXPECT_LE(e256, e64) << "level " << l;  // equal where the lobe's width raised both counts
    }
}

TEST(Ibl, SampleCountChosenFromTheRequestedError) {
    // With a target error each level's count doubles until the error at 128 probe texels,
    // against the exact sum there, is within it: the whole level's error against the exact
    // chain then stays near the target, and a tighter target takes at least as many samples.
    AnalyticEnv env;
    env.lobePeak = 50.0;
    const EnvMap src = makeAnalytic(Format::LatLong, 256, env);
    SpecularOptions base = smallChain(PrefilterMethod::Exact);
    base.size = 64;
    base.levels = 5;  // roughness 0, 1/4, 1/2, 3/4, 1 on faces of 64 down to 4
    const SpecularChain exact = prefilterSpecular(src, base);
    base.method = PrefilterMethod::Importance;
    std::vector<int> previous(exact.levels.size(), 0);
    int notMet = 0;
    for (double target : {0.02, 0.005, 0.001}) {
        SpecularOptions o = base;
        o.targetError = target;
        const SpecularChain fast = prefilterSpecular(src, o);
        for (std::size_t l = 1; l < fast.levels.size(); ++l) {
            const SpecularLevel& info = fast.info[l];
            const double measured = relativeRmse(fast.levels[l], exact.levels[l]);
            EXPECT_GT(info.estimatedError, 0.0) << l;
            // The probes estimate the level's error to within a factor of two.
            EXPECT_LT(std::abs(std::log(info.estimatedError / measured)), std::log(2.0)) << "level " << l;
            if (info.targetMet) {
                EXPECT_LE(info.estimatedError, target) << "level " << l;
                EXPECT_LT(measured, 1.5 * target) << "level " << l;
            } else {
                // Short of the target only where doubling stopped paying: the pyramid's floor.
                EXPECT_GT(info.estimatedError, target) << "level " << l;
                EXPECT_LT(info.samples, 65536) << "level " << l;
                ++notMet;
            }
            EXPECT_GE(info.samples, previous[l]) << "level " << l;
            previous[l] = info.samples;
        }
    }
    // Measured: at 0.1% the level of roughness 1/4 stops at 0.15% (2080 samples), where the
    // bilinear pyramid's reconstruction of the lobe dominates; the rougher levels reach it.
    EXPECT_GE(notMet, 1);
    SpecularOptions bad = base;
    bad.targetError = 1.5;
    EXPECT_THROW(prefilterSpecular(src, bad), Error);
}

TEST(Ibl, SeamsContinuousAtEveryLevel) {
    AnalyticEnv env;
    env.lobePeak = 20.0;
    env.lobeWidthDeg = 10.0;
    env.lobeDir = glm::normalize(Vec3d(1, 1, 1));  // on a cube corner: three faces share it
    const EnvMap src = makeAnalytic(Format::LatLong, 256, env);
    for (PrefilterMethod method : {PrefilterMethod::Exact, PrefilterMethod::Importance}) {
        const SpecularChain chain = prefilterSpecular(src, smallChain(method));
        for (std::size_t l = 0; l < chain.levels.size(); ++l)
            EXPECT_LT(seamRatio(chain.levels[l]), 2.0) << modeName(method) << " level " << l;
    }
    IrradianceOptions io;
    EXPECT_LT(seamRatio(irradianceCube(src, io)), 2.0);
}

TEST(Ibl, SmallBrightSunKeepsEnergyWithoutFireflies) {
    // A 0.5-degree sun of radiance 1e5 over a sky of 1: its energy goes into the texel of a
    // 1024-wide lat-long that holds its direction.
    const EnvMap src = smallBrightSun();
    const double sunOmega = 2 * kPi<double> * (1 - std::cos(0.25 * kPi<double> / 180));
    const SpecularChain exact = prefilterSpecular(src, smallChain(PrefilterMethod::Exact));
    SpecularOptions o = smallChain(PrefilterMethod::Importance);
    o.samples = 256;
    const SpecularChain fast = prefilterSpecular(src, o);
    const double total = integral(exact.levels[0]);
    EXPECT_NEAR(total, 4 * kPi<double> + 1e5 * sunOmega, 1e-4 * total);
    for (std::size_t l = 1; l < exact.levels.size(); ++l) {
        // Energy: the convolution's kernel depends on n.l only and is normalised, so it keeps
        // the integral; the exact one to its cutoff and the output's quadrature, the fast one
        // to its sampling (measured: 2.7% more at roughness 1 on 4 x 4 faces).
        EXPECT_NEAR(integral(exact.levels[l]) / total, 1.0, 2e-3) << "exact level " << l;
        EXPECT_NEAR(integral(fast.levels[l]) / total, 1.0, 0.035) << "fast level " << l;
        // Fireflies: texel-to-texel roughness of the fast chain no worse than 1.5 x the exact one's.
        EXPECT_LT(roughnessOfTexels(fast.levels[l]), 1.5 * roughnessOfTexels(exact.levels[l]) + 1e-6) << "level " << l;
        // A point-like source is the hard case of filtered importance sampling: measured 0.045
        // to 0.09 at 256 samples (docs/ibl.md).
        EXPECT_LT(relativeRmse(fast.levels[l], exact.levels[l]), 0.15) << "level " << l;
    }
}

namespace {

// A 2048-wide lat-long sky 1 + 0.5 y with a disk sun of radius `radiusDeg` and coloured
// radiance added to the texels whose centres it covers; returns the sun's exact irradiance
// and sets `centroid` to the covered texels' solid-angle-weighted mean direction.
Vec3d skyWithSun(EnvMap& m, const Vec3d& dir, double radiusDeg, const Vec3d& radiance, Vec3d* centroid = nullptr) {
    m = EnvMap(Format::LatLong, 2048, 3);
    Vec3d e(0.0), c(0.0);
    const double cosR = std::cos(radiusDeg * kPi<double> / 180);
    for (int y = 0; y < m.faceHeight(); ++y)
        for (int x = 0; x < m.faceWidth(); ++x) {
            const Vec3d d = faceToDirection(Format::LatLong, 0, (x + 0.5) / m.faceWidth(), (y + 0.5) / m.faceHeight());
            Vec3d v(1.0 + 0.5 * d.y);
            if (glm::dot(d, dir) >= cosR) {
                v += radiance;
                const double omega = latlong::Mapping::texelSolidAngle(Grid::Cell, 2048, x, y);
                e += radiance * omega;
                c += omega * d;
            }
            for (int k = 0; k < 3; ++k) m.face(0).at(x, y)[k] = float(v[k]);
        }
    if (centroid) *centroid = glm::normalize(c);
    return e;
}

Vec3d latlongIntegral(const EnvMap& m) {
    Vec3d s(0.0);
    for (int y = 0; y < m.faceHeight(); ++y)
        for (int x = 0; x < m.faceWidth(); ++x) {
            const float* p = m.face(0).at(x, y);
            s += Vec3d(p[0], p[1], p[2]) * latlong::Mapping::texelSolidAngle(Grid::Cell, m.size(), x, y);
        }
    return s;
}

}  // namespace

TEST(Ibl, SunIsExtractedAsADirectionalLightAndTheMapKeepsItsIntegral) {
    const Vec3d dir = glm::normalize(Vec3d(0.4, 0.6, -0.7));
    const Vec3d radiance(5e4, 4e4, 3e4);
    EnvMap m;
    Vec3d centroid;
    const Vec3d truth = skyWithSun(m, dir, 0.5, radiance, &centroid);
    const Vec3d before = latlongIntegral(m);
    const Sun found = findSun(m);  // the same sun, the map left as it is
    EXPECT_EQ(latlongIntegral(m), before);
    const Sun sun = extractSun(m);
    ASSERT_TRUE(sun.found);
    EXPECT_TRUE(found.found);
    EXPECT_EQ(found.irradiance, sun.irradiance);
    EXPECT_EQ(found.direction, sun.direction);
    EXPECT_EQ(found.texels, sun.texels);
    // The disk covers about 80 texels of 0.14 x 0.18 degrees: the light's direction is their
    // centroid (within a third of a texel of the disk's centre), its solid angle theirs.
    auto degreesBetween = [](const Vec3d& a, const Vec3d& b) {
        return std::acos(std::min(1.0, glm::dot(a, b))) * 180 / kPi<double>;
    };
    EXPECT_LT(degreesBetween(sun.direction, centroid), 1e-3);
    EXPECT_LT(degreesBetween(sun.direction, dir), 0.06);
    EXPECT_NEAR(sun.angularRadius * 180 / kPi<double>, 0.5, 0.03);
    for (int k = 0; k < 3; ++k) {
        // What the disk added, less the sky's slope across it (1e-5 of the light).
        EXPECT_NEAR(sun.irradiance[k], truth[k], 1e-4 * truth[k]) << k;
        EXPECT_NEAR(sun.radiance[k], radiance[k], 2e-3 * radiance[k]) << k;
    }
    EXPECT_NEAR(sun.sky.x, 1.0 + 0.5 * dir.y, 0.01);
    auto lum = [](const Vec3d& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; };
    EXPECT_NEAR(sun.share, lum(truth) / (lum(truth) + 4 * kPi<double>), 1e-4);  // the sky's integral is 4 pi
    // The map and the light together keep the map's integral (to float rounding of the fill),
    // and no sun is left in the map.
    const Vec3d after = latlongIntegral(m);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(after[k] + sun.irradiance[k], before[k], 1e-6 * before[k]) << k;
    EXPECT_FALSE(extractSun(m).found);
    // The same sun in a cube map (area filtered) gives the same light.
    EnvMap again;
    skyWithSun(again, dir, 0.5, radiance);
    ConvertOptions co;
    co.to = Format::Cube;
    co.size = 512;
    co.filter = Filter::Area;
    EnvMap cube = convert(again, co);
    const Sun cubeSun = extractSun(cube);
    ASSERT_TRUE(cubeSun.found);
    EXPECT_LT(degreesBetween(cubeSun.direction, centroid), 0.02);
    EXPECT_NEAR(cubeSun.irradiance.x, truth.x, 2e-3 * truth.x);
}

TEST(Ibl, NoSunInASmoothMapAndOptionsOutOfRange) {
    EnvMap m = makeAnalytic(Format::Cube, 64, AnalyticEnv{});
    const EnvMap copy = m;
    const Sun sun = extractSun(m);
    EXPECT_FALSE(sun.found);
    EXPECT_GT(sun.peakOverSky, 0.0);
    EXPECT_LT(sun.peakOverSky, 20.0);
    for (int f = 0; f < 6; ++f)  // left as it was
        EXPECT_EQ(std::memcmp(m.face(f).at(0, 0), copy.face(f).at(0, 0), sizeof(float) * 64 * 64 * std::size_t(m.channels())), 0);
    SunOptions o;
    o.radius = 0;
    EXPECT_THROW(extractSun(m, o), Error);
    o = {};
    o.threshold = 1;
    EXPECT_THROW(extractSun(m, o), Error);
}

TEST(Ibl, SameResultForAnyThreadCount) {
    AnalyticEnv env;
    env.lobePeak = 10.0;
    const EnvMap src = makeAnalytic(Format::Cube, 16, env);
    for (PrefilterMethod method : {PrefilterMethod::Exact, PrefilterMethod::Importance}) {
        SpecularOptions o = smallChain(method);
        o.size = 16;
        o.levels = 3;
        o.threads = 1;
        const SpecularChain one = prefilterSpecular(src, o);
        o.threads = 3;
        const SpecularChain three = prefilterSpecular(src, o);
        for (std::size_t l = 0; l < one.levels.size(); ++l)
            EXPECT_EQ(one.levels[l].storage().pixels(), three.levels[l].storage().pixels()) << l;
    }
    EXPECT_EQ(projectSh(src, 1).c[4].x, projectSh(src, 3).c[4].x);
}

TEST(Ibl, OptionsOutOfRangeAreUsageErrors) {
    const EnvMap src = constantMap(Format::Cube, 8, 1.0f);
    auto expectUsage = [&](SpecularOptions o) {
        try {
            prefilterSpecular(src, o);
            ADD_FAILURE() << "no error";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), Error::Kind::Usage) << e.what();
        }
    };
    SpecularOptions o;
    o.size = 24;
    expectUsage(o);
    o = {};
    o.size = 16;
    o.levels = 6;
    expectUsage(o);
    o.levels = 2;
    o.roughness = {0, 1.5};
    expectUsage(o);
    o.roughness = {0, 0.5, 1};
    expectUsage(o);
    o = {};
    o.size = 16;
    EXPECT_EQ(specularRoughness(o), (std::vector<double>{0, 1.0 / 2, 1}));
}

// ---- DFG ----------------------------------------------------------------------------------

namespace {

// ∫ f(l, h) dl over the hemisphere n = +Z for v = (sqrt(1 - mu^2), 0, mu), h the half vector of
// v and l, by a 2000 x 400 midpoint rule in (theta_l, phi_l): the tables' independent check.
template <class F> double hemisphereIntegral(double mu, F f) {
    const Vec3d v{std::sqrt(1 - mu * mu), 0, mu};
    const int nt = 2000, np = 400;
    double s = 0;
    for (int i = 0; i < nt; ++i) {
        const double t = (i + 0.5) / nt * kPi<double> / 2;
        for (int j = 0; j < np; ++j) {
            const double ph = (j + 0.5) / np * 2 * kPi<double>;
            const Vec3d l{std::sin(t) * std::cos(ph), std::sin(t) * std::sin(ph), std::cos(t)};
            s += f(l, glm::normalize(l + v)) * std::sin(t);
        }
    }
    return s * (kPi<double> / 2 / nt) * (2 * kPi<double> / np);
}

}  // namespace

TEST(Ibl, DfgTableAgainstIndependentQuadrature) {
    DfgOptions o;
    o.size = 16;
    o.samples = 4096;
    const Image lut = dfgTable(o);
    // The directional albedo for F = 1 by a midpoint rule over the hemisphere of l:
    // ∫ D G2 / (4 (n.v)) dl with the height-correlated G2.
    auto albedo = [](double mu, double alpha) {
        auto lambda = [&](double c) { return 0.5 * (std::sqrt(1 + alpha * alpha * (1 - c * c) / (c * c)) - 1); };
        return hemisphereIntegral(mu, [&](const Vec3d& l, const Vec3d& h) {
            return ibl::ggxD(alpha, h.z) * (1 / (1 + lambda(mu) + lambda(l.z))) / (4 * mu);
        });
    };
    for (int i : {3, 8, 15})
        for (int j : {4, 10, 15}) {
            const double mu = (i + 0.5) / 16, r = (j + 0.5) / 16;
            const float* p = lut.at(i, j);
            EXPECT_NEAR(p[2], albedo(mu, r * r), 0.01) << "n.v " << mu << " roughness " << r;
            EXPECT_NEAR(p[0] + p[1], p[2], 1e-6);
            EXPECT_GE(p[1], 0.0f);
            EXPECT_LE(p[2], 1.0f + 1e-3f);
        }
}

TEST(Ibl, SheenTableAgainstIndependentQuadrature) {
    DfgOptions o;
    o.size = 16;
    o.samples = 4096;
    const Image lut = sheenTable(o);
    ASSERT_EQ(lut.channels(), 1);
    // ∫ D_charlie(h) V (n.l) dl by a midpoint rule over the hemisphere of l, written out here
    // from Estevez and Kulla 2017 and Neubelt and Pettineo 2013.
    auto albedo = [](double mu, double alpha) {
        return hemisphereIntegral(mu, [&](const Vec3d& l, const Vec3d& h) {
            const double sinH = std::sqrt(std::max(0.0, 1 - h.z * h.z));
            const double d = (2 + 1 / alpha) * std::pow(sinH, 1 / alpha) / (2 * kPi<double>);
            return d / (4 * (l.z + mu - l.z * mu)) * l.z;
        });
    };
    for (int i : {2, 8, 15})
        for (int j : {6, 10, 15}) {
            const double mu = (i + 0.5) / 16, r = (j + 0.5) / 16;
            const double ref = albedo(mu, r * r);
            EXPECT_NEAR(lut.at(i, j)[0], ref, 0.01 * ref) << "n.v " << mu << " roughness " << r;
        }
    // A rougher sheen reflects more towards a normal view and less at grazing: the table
    // falls along n.v at roughness 1 and rises with roughness at n.v = 1.
    EXPECT_GT(lut.at(0, 15)[0], lut.at(15, 15)[0]);
    EXPECT_GT(lut.at(15, 15)[0], lut.at(15, 4)[0]);
}

// ---- files --------------------------------------------------------------------------------

namespace {

// A small chain (faces of 16, 3 levels, importance sampled) of an analytic map with a lobe.
SpecularChain chainForFiles() {
    AnalyticEnv env;
    env.lobePeak = 5.0;
    SpecularOptions o = smallChain(PrefilterMethod::Importance);
    o.size = 16;
    o.levels = 3;
    return prefilterSpecular(makeAnalytic(Format::LatLong, 64, env), o);
}

}  // namespace

TEST(Ibl, SpecularChainWritesItsOwnLevelsToKtx2) {
    const SpecularChain chain = chainForFiles();
    test::TempDir dir;
    WriteOptions w;
    w.half = false;
    writeCubeMipChain(chain.levels, dir / "s.ktx2", w);
    const std::string bytes = test::readText(dir / "s.ktx2");
    auto u32 = [&](std::size_t at) {
        std::uint32_t v;
        std::memcpy(&v, bytes.data() + at, 4);
        return v;
    };
    auto u64 = [&](std::size_t at) {
        std::uint64_t v;
        std::memcpy(&v, bytes.data() + at, 8);
        return v;
    };
    ASSERT_GT(bytes.size(), 80u);
    EXPECT_EQ(u32(12 + 4 * 7), 3u);  // levelCount
    for (int l = 0; l < 3; ++l) {
        const std::size_t offset = std::size_t(u64(80 + 24 * std::size_t(l)));
        const int n = 16 >> l;
        ASSERT_EQ(u64(80 + 24 * std::size_t(l) + 8), std::uint64_t(6 * n * n * 16));
        // Face +Y, texel (1, 0), green: the prefiltered level, not a box mip of level 0.
        float g;
        std::memcpy(&g, bytes.data() + offset + (std::size_t(2 * n * n) + 1) * 16 + 4, 4);
        EXPECT_EQ(g, chain.levels[std::size_t(l)].face(2).at(1, 0)[1]) << l;
    }
    try {
        writeCubeMipChain(chain.levels, dir / "s.png");
        ADD_FAILURE() << "a PNG chain was written";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::Usage);
    }
}

TEST(Ibl, SpecularChainWritesAMipMappedOpenExrCube) {
    const SpecularChain chain = chainForFiles();
    test::TempDir dir;
    writeCubeMipChain(chain.levels, dir / "s.exr");  // float
    Imf::TiledInputFile in((dir / "s.exr").c_str());
    ASSERT_EQ(in.header().tileDescription().mode, Imf::MIPMAP_LEVELS);
    EXPECT_EQ(in.header().tileDescription().roundingMode, Imf::ROUND_DOWN);
    // 16 x 96 halves to 1 x 1: floor(log2(96)) + 1 = 7 levels.
    ASSERT_EQ(in.numLevels(), 7);
    EXPECT_EQ(in.header().findTypedAttribute<Imf::StringAttribute>("envmap:levels")->value(), "3");
    std::vector<std::vector<float>> got;
    for (int l = 0; l < in.numLevels(); ++l) {
        const int w = in.levelWidth(l), h = in.levelHeight(l);
        std::vector<float> px(std::size_t(w) * std::size_t(h) * 3);
        Imf::FrameBuffer fb;
        for (int k = 0; k < 3; ++k)
            fb.insert(std::string(1, "RGB"[k]), Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(px.data() + k), 12, 12 * std::size_t(w)));
        in.setFrameBuffer(fb);
        in.readTiles(0, in.numXTiles(l) - 1, 0, in.numYTiles(l) - 1, l);
        got.push_back(px);
    }
    for (int l = 0; l < 3; ++l) {  // the chain's own levels, faces stacked
        EXPECT_EQ(in.levelWidth(l), 16 >> l);
        EXPECT_EQ(in.levelHeight(l), 6 * (16 >> l));
        EXPECT_EQ(got[std::size_t(l)], chain.levels[std::size_t(l)].storage().pixels()) << l;
    }
    // Level 3 (2 x 12), past the chain: as every mip-mapped OpenEXR output continues, the mean
    // of level 2's 2 x 2 texels weighted by their exact solid angles (io/map_mips.cpp).
    const std::vector<float>& l2 = got[2];
    double s = 0, w = 0;
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            const double om = cube::Mapping::texelSolidAngle(Grid::Cell, 4, i, j);
            s += om * l2[(std::size_t(j) * 4 + std::size_t(i)) * 3];
            w += om;
        }
    EXPECT_NEAR(got[3][0], s / w, 1e-6 * std::abs(s / w));
    // libenvmap reads level 0 back as the cell-grid cube it is.
    const EnvMap back = readEnvMap(dir / "s.exr");
    EXPECT_EQ(back.format(), Format::Cube);
    EXPECT_EQ(back.grid(), Grid::Cell);
    EXPECT_EQ(back.storage().pixels(), chain.levels[0].storage().pixels());
}

TEST(Ibl, CubeMipChainReadsBackTheLevelsWritten) {
    const SpecularChain chain = chainForFiles();
    test::TempDir dir;
    writeCubeMipChain(chain.levels, dir / "s.exr");
    // envmap:levels (3) of OpenEXR's 7, bit for bit, in libenvmap's convention.
    const std::vector<EnvMap> back = readCubeMipChain(dir / "s.exr");
    ASSERT_EQ(back.size(), chain.levels.size());
    for (std::size_t l = 0; l < back.size(); ++l) {
        EXPECT_EQ(back[l].format(), Format::Cube);
        EXPECT_EQ(back[l].grid(), Grid::Cell);
        EXPECT_EQ(back[l].size(), chain.levels[l].size()) << l;
        EXPECT_EQ(back[l].convention(), Convention::OpenGl);
        EXPECT_EQ(back[l].storage().pixels(), chain.levels[l].storage().pixels()) << l;
    }
    // A chain stored in another convention comes back tagged with it, its texels as stored.
    std::vector<EnvMap> stored;
    for (const EnvMap& m : chain.levels) stored.push_back(inConvention(m, Convention::Direct3d));
    writeCubeMipChain(stored, dir / "d.exr");
    const std::vector<EnvMap> d3d = readCubeMipChain(dir / "d.exr");
    ASSERT_EQ(d3d.size(), stored.size());
    EXPECT_EQ(d3d[1].convention(), Convention::Direct3d);
    EXPECT_EQ(d3d[1].storage().pixels(), stored[1].storage().pixels());
    // A file that is not a mip-mapped cube is an input error.
    writeEnvMap(chain.levels[0], dir / "flat.exr");
    try {
        readCubeMipChain(dir / "flat.exr");
        ADD_FAILURE() << "a scanline file was read as a chain";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::Input);
        EXPECT_NE(std::string(e.what()).find("MIPMAP_LEVELS"), std::string::npos) << e.what();
    }
    // KTX2 and DDS chains, float: their levels bit for bit; half: within half's rounding.
    WriteOptions f;  // float
    for (const char* name : {"s.ktx2", "s.dds"}) {
        writeCubeMipChain(chain.levels, dir / name, f);
        const std::vector<EnvMap> c = readCubeMipChain(dir / name);
        ASSERT_EQ(c.size(), chain.levels.size()) << name;
        for (std::size_t l = 0; l < c.size(); ++l) {
            EXPECT_EQ(c[l].size(), chain.levels[l].size()) << name << " " << l;
            EXPECT_EQ(c[l].storage().pixels(), chain.levels[l].storage().pixels()) << name << " " << l;
        }
    }
    WriteOptions half;
    half.half = true;
    writeCubeMipChain(chain.levels, dir / "h.ktx2", half);
    const std::vector<EnvMap> h = readCubeMipChain(dir / "h.ktx2");
    ASSERT_EQ(h.size(), chain.levels.size());
    double worst = 0;
    for (std::size_t l = 0; l < h.size(); ++l)
        for (std::size_t i = 0; i < h[l].storage().pixels().size(); ++i) {
            const double a = h[l].storage().pixels()[i], b = chain.levels[l].storage().pixels()[i];
            worst = std::max(worst, std::abs(a - b) / std::max(std::abs(b), 1e-3));
        }
    EXPECT_GT(worst, 0.0);
    EXPECT_LT(worst, 1.0 / 1024);  // half: 11 significant bits
}
