// Exact texel solid angles and distortion (envmap/mapping/solid_angle.h, analyze.h):
// totals, known limits, agreement with brute-force integration and with a 113-bit reference,
// stability at every size, and how much the textbook formulas lose.
#include <envmap/formats.h>
#include <envmap/analyze.h>
#include <envmap/envmap.h>
#include <envmap/mapping/solid_angle.h>

#include "solid_angle_accuracy.h"
#include "solid_angle_internal.h"
#include "solid_angle_reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace envmap;

namespace {

constexpr double kPiD = kPi<double>;
constexpr auto kFormats = kAllFormats;  // every format of the registry
const Grid kGrids[] = {Grid::Cell, Grid::Node};

bool validSize(Format f, int n) { return f != Format::LatLong || (n >= 2 && n % 2 == 0); }

// Sum of every texel of one face, in long double (one face; every face has the same values).
long double faceSum(Format f, Grid g, int n) {
    const FaceDims d = faceDims(f, n);
    long double s = 0;
    for (int y = 0; y < d.height; ++y)
        for (int x = 0; x < d.width; ++x) s += texelSolidAngle(f, g, n, 0, x, y);
    return s;
}

double faceTotal(Format f) {
    return 4 * kPiD / faceCount(f);  // every face of a format covers the same solid angle
}

// The area element dOmega / (du dv) of each mapping, as derived in solid_angle.h.
// dOmega / (du dv) as the mappings state it (the registry's closed forms).
double density(Format f, double u, double v) { return solidAngleDensity(f, u, v); }

// Jacobian columns d(direction)/du, d(direction)/dv by central differences.
void numericJacobian(Format f, int face, double u, double v, Vec3d& du, Vec3d& dv, double h = 1e-6) {
    du = (faceToDirection(f, face, u + h, v) - faceToDirection(f, face, u - h, v)) / (2 * h);
    dv = (faceToDirection(f, face, u, v + h) - faceToDirection(f, face, u, v - h)) / (2 * h);
}

// Midpoint rule on k x k sub-cells of the texel. Sub-cells the rim cuts are counted by their
// centre, and their whole measure (density bound x area) goes into `cutBound`.
double brute(Format f, Grid g, int n, int x, int y, int k, double& cutBound) {
    const FaceDims d = faceDims(f, n);
    const Vec2d bu = gridTexelBounds<double>(g, x, d.width), bv = gridTexelBounds<double>(g, y, d.height);
    const double hu = (bu.y - bu.x) / k, hv = (bv.y - bv.x) / k;
    double sum = 0;
    cutBound = 0;
    for (int j = 0; j < k; ++j)
        for (int i = 0; i < k; ++i) {
            const double u0 = bu.x + i * hu, v0 = bv.x + j * hv;
            const bool c00 = uvInDomain(f, u0, v0), c10 = uvInDomain(f, u0 + hu, v0), c01 = uvInDomain(f, u0, v0 + hv),
                       c11 = uvInDomain(f, u0 + hu, v0 + hv);
            const double uc = u0 + 0.5 * hu, vc = v0 + 0.5 * hv;
            if (c00 && c10 && c01 && c11) {
                sum += density(f, uc, vc) * hu * hv;
            } else if (c00 || c10 || c01 || c11) {
                sum += uvInDomain(f, uc, vc) ? density(f, uc, vc) * hu * hv : 0.0;
                cutBound += 16.0 * hu * hv;  // the disk densities are at most 16 per du dv
            }
        }
    return sum;
}

}  // namespace

TEST(SolidAngle, TexelSpanMatchesGridTexelBounds) {
    for (Grid g : kGrids)
        for (int n : {1, 2, 3, 4, 7, 100, 65536})
            for (int i : {0, 1, n / 2, n - 2, n - 1}) {
                if (i < 0 || i >= n) continue;
                const Vec2d b = gridTexelBounds<double>(g, i, n);
                const TexelSpan s = texelSpan(g, i, n);
                EXPECT_NEAR(s.lo(), 2 * b.x - 1, 1e-15) << n << " " << i;
                EXPECT_NEAR(s.hi(), 2 * b.y - 1, 1e-15) << n << " " << i;
            }
}

TEST(SolidAngle, AreaElementsMatchTheMappingsJacobian) {
    // The densities the brute-force integration uses, against |d/du x d/dv| of toDirection.
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> U(0.02, 0.98);
    for (Format f : kFormats)
        for (int i = 0; i < 2000; ++i) {
            const double u = U(rng), v = U(rng);
            const double s = 2 * u - 1, t = 2 * v - 1;
            if (isDisk(f) && s * s + t * t > 0.95) continue;
            Vec3d du, dv;
            numericJacobian(f, f == Format::Paraboloid ? 1 : 0, u, v, du, dv);
            EXPECT_NEAR(glm::length(glm::cross(du, dv)) / density(f, u, v), 1.0, 1e-6) << toString(f) << " " << u << " " << v;
        }
}

TEST(SolidAngle, TotalsAreFourPiAtEverySmallSize) {
    for (Format f : kFormats)
        for (Grid g : kGrids)
            for (int n = 1; n <= 130; ++n) {
                if (!validSize(f, n)) continue;
                const double rel = double(std::abs(faceSum(f, g, n) - faceTotal(f)) / faceTotal(f));
                EXPECT_LT(rel, 1e-13) << toString(f) << " " << toString(g) << " n=" << n;
            }
}

TEST(SolidAngle, TotalsAreFourPiAtLargeSizes) {
    // Full sums (over one representative of each symmetry class, double-double) ...
    for (Format f : kFormats)
        for (Grid g : kGrids)
            for (int n : {1023, 2048}) {
                if (!validSize(f, n)) continue;
                AnalyzeOptions o;
                o.threads = 2;
                const SamplingStats s = analyzeSampling(f, n, g, o);
                EXPECT_LT(std::abs(s.totalSolidAngle - 4 * kPiD) / (4 * kPiD), 1e-14) << toString(f) << " n=" << n;
            }
    // ... all of a 65536-wide lat-long (every column of a row is the same class) ...
    for (Grid g : kGrids) {
        const SamplingStats s = analyzeSampling(Format::LatLong, 65536, g);
        EXPECT_LT(std::abs(s.totalSolidAngle - 4 * kPiD) / (4 * kPiD), 1e-14);
    }
    // ... and at 65535/65536 per face by additivity: the texels of sampled rows add up to
    // the solid angle of the row's strip, and the strips add up to the face.
    for (Grid g : kGrids)
        for (int n : {65535, 65536}) {
            for (Format f : {Format::Cube, Format::Sphere, Format::Paraboloid}) {
                auto strip = [&](int y) {
                    const TexelSpan sy = texelSpan(g, y, n);
                    const TexelSpan fx{-sy.d, sy.d, sy.d};  // the whole row, [-1, 1]
                    return f == Format::Cube     ? cube::spanSolidAngle(fx, sy)
                           : f == Format::Sphere ? sphere::spanSolidAngle(fx, sy.mirrored())
                                                 : paraboloid::spanSolidAngle(fx, sy.mirrored());
                };
                long double strips = 0;
                for (int y = 0; y < n; ++y) strips += strip(y);
                EXPECT_LT(double(std::abs(strips - faceTotal(f)) / faceTotal(f)), 1e-13) << toString(f) << " n=" << n;
                for (int y : {0, 1, 77, n / 3, n / 2, n - 1}) {
                    long double row = 0;
                    for (int x = 0; x < n; ++x) row += texelSolidAngle(f, g, n, 0, x, y);
                    EXPECT_NEAR(double(row / strip(y)), 1.0, 1e-12) << toString(f) << " n=" << n << " row " << y;
                }
            }
        }
}

TEST(SolidAngle, CubeRatioTendsToThreeRootThree) {
    // Largest texel at the face centre, smallest in the corner (1 + s^2 + t^2)^(3/2) = 3^(3/2).
    // On the node grid (OpenEXR) the corner texel is a quarter texel: 4 x 3^(3/2).
    for (Grid g : kGrids)
        for (int n : {4096, 65536}) {
            const double ratio = cube::texelSolidAngle(g, n, n / 2, n / 2) / cube::texelSolidAngle(g, n, 0, 0);
            const double limit = (g == Grid::Cell ? 1 : 4) * 3 * std::sqrt(3.0);
            // deviation from the limit is O(1/n) (the corner texel's density varies across it)
            EXPECT_NEAR(ratio / limit, 1.0, 4.0 / n) << n;
        }
    const SamplingStats s = analyzeSampling(Format::Cube, 2048, Grid::Cell);
    EXPECT_NEAR(s.ratioMaxMin / (3 * std::sqrt(3.0)), 1.0, 4.0 / 2048);
    EXPECT_GT(s.ratioMaxMin, analyzeSampling(Format::Cube, 256, Grid::Cell).ratioMaxMin);  // increasing towards it
}

TEST(SolidAngle, ParaboloidRatioTendsToFour) {
    // density 4 at the centre, 1 on the rim; the texels wholly inside stop O(1/n) short of it
    for (int n : {512, 2048}) {
        const SamplingStats s = analyzeSampling(Format::Paraboloid, n, Grid::Cell);
        EXPECT_NEAR(s.ratioMaxMin / 4.0, 1.0, 8.0 / n) << n;
        EXPECT_LT(s.ratioMaxMin, 4.0);
    }
}

TEST(SolidAngle, LatLongRowRatioInClosedForm) {
    // Cell grid: equator row over polar row; H even: cot(pi / 2H); H odd: 1 / sin(pi / 2H).
    for (int w : {8, 10, 512, 1026, 65534, 65536}) {
        const int h = w / 2;
        const double a = kPiD / (2 * h);
        const double expect = h % 2 == 0 ? 1 / std::tan(a) : 1 / std::sin(a);
        const SamplingStats s = analyzeSampling(Format::LatLong, w, Grid::Cell);
        EXPECT_NEAR(s.ratioMaxMin / expect, 1.0, 1e-13) << w;
        const double rows = latlong::texelSolidAngle(Grid::Cell, w, 0, h / 2) / latlong::texelSolidAngle(Grid::Cell, w, 0, 0);
        EXPECT_NEAR(rows / expect, 1.0, 1e-13) << w;
    }
    // Node grid (OpenEXR), H odd: a row is centred on the equator; the corner texel is half a
    // column by half a row at the pole: ratio 4 cot(pi / 4(H - 1)).
    for (int w : {10, 514, 65534}) {
        const int h = w / 2;
        ASSERT_EQ(h % 2, 1);
        const double expect = 4 / std::tan(kPiD / (4 * (h - 1)));
        const SamplingStats s = analyzeSampling(Format::LatLong, w, Grid::Node);
        EXPECT_NEAR(s.ratioMaxMin / expect, 1.0, 1e-12) << w;
    }
}

TEST(SolidAngle, SphereMapIsEqualArea) {
    // Lambert's equal-area projection: every texel wholly inside the disk is 16 / n^2.
    for (Grid g : kGrids)
        for (int n : {5, 64, 1001, 65536}) {
            const double span = g == Grid::Cell ? n : n - 1;
            const double expect = 16.0 / (span * span);
            for (int y : {n / 2, n / 3, n / 5})
                for (int x = 0; x < n; x += std::max(1, n / 97))
                    if (texelCoverage(Format::Sphere, g, n, x, y) == DiskCoverage::Inside) {
                        EXPECT_NEAR(sphere::texelSolidAngle(g, n, x, y) / expect, 1.0, 1e-15);
                    }
        }
}

TEST(SolidAngle, AgreesWithBruteForceIntegration) {
    for (Format f : kFormats)
        for (Grid g : kGrids)
            for (int n : {1, 2, 3, 4, 6, 9, 32}) {
                if (!validSize(f, n)) continue;
                const FaceDims d = faceDims(f, n);
                for (int y = 0; y < d.height; y += std::max(1, d.height / 6))
                    for (int x = 0; x < d.width; x += std::max(1, d.width / 6)) {
                        const bool cut = texelCoverage(f, g, n, x, y) == DiskCoverage::Partial;
                        const int k = cut ? 256 : 48;
                        double cut1, cut2;
                        const double i1 = brute(f, g, n, x, y, k, cut1), i2 = brute(f, g, n, x, y, 2 * k, cut2);
                        // midpoint rule: error of i2 about |i2 - i1| / 3 on smooth parts; plus
                        // the measure of the sub-cells the rim cuts
                        const double tol = std::abs(i2 - i1) + cut2 + 1e-13 * std::abs(i2);
                        const double exact = texelSolidAngle(f, g, n, 0, x, y);
                        EXPECT_NEAR(exact, i2, tol) << toString(f) << " " << toString(g) << " n=" << n << " " << x << "," << y;
                        if (!cut) {
                            // The comparison has teeth. The octahedral map's density has a kink
                            // along the diamond |s| + |t| = 1, which crosses the sub-cells
                            // diagonally: the midpoint rule converges with a larger constant
                            // there (measured 2.1e-4 relative at n = 3).
                            const double teeth = f == Format::Octahedral ? 4e-4 : 2e-4;
                            EXPECT_LT(tol, teeth * exact + 1e-15) << toString(f) << " n=" << n << " " << x << "," << y;
                        }
                    }
            }
}

TEST(SolidAngle, AgreesWithTheQuadReferenceToAFewUlps) {
    for (Format f : kFormats)
        for (Grid g : kGrids)
            for (int n : {1, 2, 3, 7, 64, 1000, 4096, 65535, 65536}) {
                if (!validSize(f, n)) continue;
                const SolidAngleAccuracy a = measureSolidAngleAccuracy(f, g, n, 900, 2);
                EXPECT_LT(a.maxRelError, 2e-15) << toString(f) << " " << toString(g) << " n=" << n << " at " << a.worstX
                                                << "," << a.worstY;
                if (a.allTexels) {
                    EXPECT_LT(a.faceTotalRelError, 1e-14);
                }
                if (isDisk(f) && n >= 3) {
                    EXPECT_GT(a.partialChecked, 0);
                }
            }
}

TEST(SolidAngle, TextbookFormulasLoseDigitsAtLargeSizes) {
    // The four-corner antiderivative in float is useless at 65536 (relative error > 1) and
    // double keeps only ~6-7 digits; the library stays at the rounding level.
    const SolidAngleAccuracy c = measureSolidAngleAccuracy(Format::Cube, Grid::Cell, 65536, 400, 2);
    EXPECT_GT(c.maxRelErrorNaiveFloat, 1.0);
    EXPECT_GT(c.maxRelErrorNaiveDouble, 1e-8);
    EXPECT_LT(c.maxRelError * 1e7, c.maxRelErrorNaiveDouble);
    const SolidAngleAccuracy s = measureSolidAngleAccuracy(Format::Sphere, Grid::Cell, 65536, 400, 2);
    EXPECT_GT(s.maxRelErrorNaiveDouble, 1e-7);  // Green's theorem cancels on the rim texels
    EXPECT_LT(s.maxRelError * 1e8, s.maxRelErrorNaiveDouble);
    // At small sizes the textbook float formula is fine: the loss grows with the size.
    const SolidAngleAccuracy small = measureSolidAngleAccuracy(Format::Cube, Grid::Cell, 16, 400, 2);
    EXPECT_LT(small.maxRelErrorNaiveFloat, 1e-3);
}

TEST(SolidAngle, ParaboloidRimQuadratureHasConverged) {
    // The 20-point rule on the rim pieces against 40 points.
    double worst = 0;
    for (Grid g : kGrids)
        for (int n : {1, 2, 3, 5, 8, 13, 50, 199, 4096, 65536}) {
            const int step = std::max(1, n / 200);
            for (int y = 0; y < n; y += step)
                for (int x = 0; x < n; ++x) {
                    const TexelSpan sx = texelSpan(g, x, n), sy = texelSpan(g, y, n).mirrored();
                    if (diskCoverage(sx, sy) != DiskCoverage::Partial) continue;
                    const double a = detail::paraboloidSpanSolidAngle(sx, sy, 20);
                    const double b = detail::paraboloidSpanSolidAngle(sx, sy, 40);
                    worst = std::max(worst, std::abs(a - b) / b);
                }
        }
    EXPECT_LT(worst, 4e-15);  // the two rules agree to their rounding
}

TEST(SolidAngle, NeverNaNOrNegative) {
    auto check = [](Format f, Grid g, int n, int x, int y) {
        const double s = texelSolidAngle(f, g, n, 0, x, y);
        ASSERT_TRUE(std::isfinite(s) && s >= 0) << toString(f) << " n=" << n << " " << x << "," << y << ": " << s;
        const TexelDistortion d = texelDistortion(f, g, n, 0, x, y);
        ASSERT_FALSE(std::isnan(d.anisotropyCentre) || std::isnan(d.anisotropyWorst) || std::isnan(d.angularSize));
        ASSERT_TRUE(d.angularSize >= 0 && d.angularSize <= kPiD + 1e-12);
        if (texelCoverage(f, g, n, x, y) == DiskCoverage::Outside) ASSERT_EQ(s, 0.0);
        else ASSERT_GE(d.anisotropyWorst, 1.0);
    };
    for (Format f : kFormats)
        for (Grid g : kGrids) {
            for (int n = 1; n <= 40; ++n) {
                if (!validSize(f, n)) continue;
                const FaceDims d = faceDims(f, n);
                for (int y = 0; y < d.height; ++y)
                    for (int x = 0; x < d.width; ++x) check(f, g, n, x, y);
            }
            for (int n : {1000, 32767, 65534, 65535, 65536}) {
                if (!validSize(f, n)) continue;
                const FaceDims d = faceDims(f, n);
                for (int y : {0, 1, 2, d.height / 7, d.height / 2, d.height - 2, d.height - 1})
                    for (int x = 0; x < d.width; x += (f == Format::Cube || f == Format::LatLong) ? 613 : 1) check(f, g, n, x, y);
            }
        }
}

TEST(SolidAngle, SymmetricTexelsAreBitIdentical) {
    for (Format f : {Format::Cube, Format::Sphere, Format::Paraboloid})
        for (Grid g : kGrids)
            for (int n : {5, 8, 33}) {
                for (int y = 0; y < n; ++y)
                    for (int x = 0; x < n; ++x) {
                        const double s = texelSolidAngle(f, g, n, 0, x, y);
                        EXPECT_EQ(s, texelSolidAngle(f, g, n, 0, n - 1 - x, y));
                        EXPECT_EQ(s, texelSolidAngle(f, g, n, 0, x, n - 1 - y));
                        EXPECT_EQ(s, texelSolidAngle(f, g, n, 0, y, x));
                    }
            }
}

TEST(SolidAngle, QuadReferenceFunctions) {
    using reference::Quad;
    using M = reference::Math<Quad>;
    // Machin: pi = 16 atan(1/5) - 4 atan(1/239)
    const Quad machin = 16 * M::atan(Quad(1) / 5) - 4 * M::atan(Quad(1) / 239);
    EXPECT_LT(std::abs(double(machin - M::pi())), 1e-32);
    for (double x : {-3.0, -0.7, 1e-9, 0.3, 1.0, 2.5, 1e6}) {
        EXPECT_NEAR(double(M::atan(Quad(x))), std::atan(x), 4e-16 * std::abs(std::atan(x)));
        const Quad s = M::sqrt(Quad(x) * Quad(x));
        EXPECT_LT(std::abs(double((s - Quad(std::abs(x))) / Quad(std::abs(x)))), 1e-32);
    }
    for (double x : {-1.5, -0.2, 1e-7, 0.5, 1.57}) EXPECT_NEAR(double(M::sin(Quad(x))), std::sin(x), 3e-16);
    // sin^2 + cos^2 through sin(pi/2 - x)
    const Quad x = Quad(0.4), s = M::sin(x), c = M::sin(M::pi() / 2 - x);
    EXPECT_LT(std::abs(double(s * s + c * c - 1)), 1e-32);
}

TEST(Distortion, AnisotropyMatchesTheJacobiansSingularValues) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> U(0.03, 0.97);
    for (Format f : kFormats)
        for (Grid g : kGrids)
            for (int i = 0; i < 300; ++i) {
                const int n = f == Format::LatLong ? 64 : 63;
                const FaceDims d = faceDims(f, n);
                const int x = int(U(rng) * d.width), y = int(U(rng) * d.height);
                if (f == Format::LatLong && (y == 0 || y == d.height - 1)) continue;  // the poles are singular
                const double u = gridCentre<double>(g, x, d.width), v = gridCentre<double>(g, y, d.height);
                if (isDisk(f) &&
                    std::pow(2 * u - 1, 2) + std::pow(1 - 2 * v, 2) > 0.9)
                    continue;
                // The octahedral maps have kinks on the axes and the diamond |s| + |t| = 1:
                // central differences there straddle two pieces (the library takes one side).
                if (seamsOf(f) == Seams::OctahedralFold &&
                    (u == 0.5 || v == 0.5 || std::abs(2 * u - 1) + std::abs(2 * v - 1) == 1.0))
                    continue;
                Vec3d du, dv;
                numericJacobian(f, 0, u, v, du, dv);
                // per texel: scale by the texel's extent in u and v
                const double su = g == Grid::Cell ? 1.0 / d.width : 1.0 / (d.width - 1);
                const double sv = g == Grid::Cell ? 1.0 / d.height : 1.0 / (d.height - 1);
                du *= su;
                dv *= sv;
                const double a = glm::dot(du, du), b = glm::dot(du, dv), c = glm::dot(dv, dv);
                const double disc = std::sqrt((a - c) * (a - c) + 4 * b * b);
                const double ratio = std::sqrt((a + c + disc) / (a + c - disc));
                EXPECT_NEAR(texelDistortion(f, g, n, 0, x, y).anisotropyCentre / ratio, 1.0, 1e-6)
                    << toString(f) << " " << toString(g) << " " << x << "," << y;
            }
}

TEST(Distortion, KnownAngularSizesAndSingularities) {
    // A whole cube face: the corners (1,1,1) and (-1,-1,1) are acos(-1/3) apart.
    EXPECT_NEAR(texelDistortion(Format::Cube, Grid::Cell, 1, 0, 0, 0).angularSize, std::acos(-1.0 / 3), 1e-12);
    // The centre texel of an odd cube face: corners (+-1/n, +-1/n, 1).
    for (int n : {3, 101, 4097}) {
        const double e = 2.0 / (n * double(n));
        EXPECT_NEAR(texelDistortion(Format::Cube, Grid::Cell, n, 0, n / 2, n / 2).angularSize, std::acos((1 - e) / (1 + e)),
                    1e-12);
    }
    // One-texel disk maps and the 2x1 lat-long cover the whole sphere.
    EXPECT_NEAR(texelDistortion(Format::Sphere, Grid::Cell, 1, 0, 0, 0).angularSize, kPiD, 1e-7);
    EXPECT_NEAR(texelDistortion(Format::Paraboloid, Grid::Cell, 1, 0, 0, 0).angularSize, kPiD, 1e-12);
    EXPECT_NEAR(texelDistortion(Format::LatLong, Grid::Cell, 2, 0, 0, 0).angularSize, kPiD, 1e-12);
    // Singular points: the lat-long poles and the sphere map's rim.
    EXPECT_TRUE(std::isinf(texelDistortion(Format::LatLong, Grid::Cell, 64, 0, 5, 0).anisotropyWorst));
    EXPECT_TRUE(std::isinf(texelDistortion(Format::LatLong, Grid::Node, 64, 0, 5, 0).anisotropyCentre));
    EXPECT_TRUE(std::isfinite(texelDistortion(Format::LatLong, Grid::Cell, 64, 0, 5, 0).anisotropyCentre));
    EXPECT_TRUE(std::isinf(texelDistortion(Format::Sphere, Grid::Cell, 64, 0, 0, 31).anisotropyWorst));
    EXPECT_EQ(texelDistortion(Format::Paraboloid, Grid::Cell, 64, 0, 0, 31).anisotropyWorst, 1.0);
    // Cube: sqrt(3) in the corner.
    EXPECT_NEAR(texelDistortion(Format::Cube, Grid::Node, 64, 0, 0, 0).anisotropyCentre, std::sqrt(3.0), 1e-15);
}
