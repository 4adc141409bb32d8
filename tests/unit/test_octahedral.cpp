// The two octahedral maps (mapping/octahedral_equal_area.h, mapping/octahedral.h): round
// trips, pbrt-v4's orientation, the folds of the square, exact texel solid angles against
// numerical integration and the 113-bit reference, and lookups continuous across every fold.
#include <envmap/envmap.h>
#include <envmap/formats.h>
#include <envmap/analyze.h>
#include <envmap/convert.h>
#include <envmap/sampler.h>

#include "solid_angle_reference.h"
#include "support/analytic_env.h"
#include "support/texel_integration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace envmap;
using envmap::test::AnalyticEnv;
using envmap::test::makeAnalytic;
using envmap::test::integrateTexel;

namespace {

constexpr double kPiD = kPi<double>;
constexpr Format kOctahedral[] = {Format::OctahedralEqualArea, Format::Octahedral};

// Random directions plus the hard ones of the octahedral maps: the poles (+-Y), the horizon,
// the fold lines (the map frame's X = 0 or Y = 0 planes: our z = 0 and x = 0), the
// octahedron's vertices and the directions of the square's corners and edge mid-points.
std::vector<Vec3d> hardDirections(std::size_t random) {
    std::vector<Vec3d> dirs;
    std::mt19937_64 rng(77);
    std::normal_distribution<double> n(0.0, 1.0);
    for (std::size_t i = 0; i < random; ++i) dirs.push_back(glm::normalize(Vec3d(n(rng), n(rng), n(rng))));
    for (double x : {-1.0, -0.5, 0.0, 0.5, 1.0})
        for (double y : {-1.0, -1e-9, 0.0, 1e-9, 1.0})
            for (double z : {-1.0, -0.5, 0.0, 0.5, 1.0})
                if (x != 0 || y != 0 || z != 0) dirs.push_back(glm::normalize(Vec3d(x, y, z)));
    for (double e : {1e-3, 1e-8, 1e-12, 1e-15}) {  // near the poles and the fold planes
        dirs.push_back(glm::normalize(Vec3d(e, 1, e)));
        dirs.push_back(glm::normalize(Vec3d(-e, -1, e)));
        dirs.push_back(glm::normalize(Vec3d(0.6, 0.3, e)));
        dirs.push_back(glm::normalize(Vec3d(-e, -0.3, 0.6)));
        dirs.push_back(glm::normalize(Vec3d(0.6, e, -0.7)));
    }
    for (double t = 0; t < 2 * kPiD; t += 0.01) {  // the horizon and two fold meridians
        dirs.push_back({std::cos(t), 0.0, std::sin(t)});
        dirs.push_back({0.0, std::cos(t), std::sin(t)});
        dirs.push_back({std::cos(t), std::sin(t), 0.0});
    }
    return dirs;
}

double angle(const Vec3d& a, const Vec3d& b) { return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)); }

}  // namespace

TEST(Octahedral, DirectionToSquareToDirectionRoundTripsInDouble) {
    const std::vector<Vec3d> dirs = hardDirections(200000);
    for (Format f : kOctahedral) {
        double worst = 0;
        for (const Vec3d& d : dirs) {
            const FaceUV<double> p = directionToFace(f, d);
            ASSERT_EQ(p.face, 0);
            ASSERT_TRUE(p.u >= 0 && p.u <= 1 && p.v >= 0 && p.v <= 1) << toString(f);
            worst = std::max(worst, angle(faceToDirection(f, 0, p.u, p.v), d));
        }
        EXPECT_LT(worst, 1e-12) << toString(f);
    }
}

TEST(Octahedral, SquareToDirectionToSquareRoundTripsAndTheFloatTemplateAgrees) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    for (Format f : kOctahedral)
        visit(f, [&](auto m) {
            using M = decltype(m);
            double worst = 0, worstFloat = 0;
            for (int i = 0; i < 100000; ++i) {
                const double u = uni(rng), v = uni(rng);
                const Vec3d d = M::toDirection(0, u, v);
                EXPECT_NEAR(glm::length(d), 1.0, 1e-15);
                const FaceUV<double> p = M::toFace(d);
                worst = std::max({worst, std::abs(p.u - u), std::abs(p.v - v)});
                const Vec3f df = M::toDirection(0, float(u), float(v));
                worstFloat = std::max(worstFloat, angle(Vec3d(df), d));
            }
            EXPECT_LT(worst, 1e-13) << M::label;
            EXPECT_LT(worstFloat, 2e-6) << M::label;
        });
}

// pbrt-v4's orientation: the square's centre is the map frame's +Z (our +Y), the corners -Z,
// u -> +X (our -Z), v -> +Y (our +X); and pbrt's formulas (EqualAreaSquareToSphere) at a few
// points worked by hand: (u, v) = (1, 1/2) is (0, 0, -1)... in the map frame.
TEST(Octahedral, OrientationIsPbrtsLightFrame) {
    for (Format f : kOctahedral) {
        auto dir = [&](double u, double v) { return faceToDirection(f, 0, u, v); };
        EXPECT_LT(angle(dir(0.5, 0.5), Vec3d(0, 1, 0)), 1e-15) << toString(f);
        for (double u : {0.0, 1.0})
            for (double v : {0.0, 1.0}) EXPECT_LT(angle(dir(u, v), Vec3d(0, -1, 0)), 1e-15) << toString(f);
        // The diamond's vertices: map +X = our -Z at (1, 1/2), map +Y = our +X at (1/2, 1).
        EXPECT_LT(angle(dir(1.0, 0.5), Vec3d(0, 0, -1)), 1e-15) << toString(f);
        EXPECT_LT(angle(dir(0.0, 0.5), Vec3d(0, 0, 1)), 1e-15) << toString(f);
        EXPECT_LT(angle(dir(0.5, 1.0), Vec3d(1, 0, 0)), 1e-15) << toString(f);
        EXPECT_LT(angle(dir(0.5, 0.0), Vec3d(-1, 0, 0)), 1e-15) << toString(f);
    }
    // Equal-area: pbrt's (u, v) = (0.75, 0.5) -> r = 1/2, phi = 0: (sqrt(7)/4, 0, 3/4).
    const Vec3d p = faceToDirection(Format::OctahedralEqualArea, 0, 0.75, 0.5);
    EXPECT_LT(angle(p, fromOctahedralFrame(Vec3d(std::sqrt(7.0) / 4, 0, 0.75))), 1e-15);
    // ... and a lower-half point: (u, v) = (0.875, 0.875): s = t = 3/4, folded a = b = 1/4,
    // r = 1/2, phi = pi/4, z = -3/4.
    const double xy = std::sqrt(7.0) / 4 / std::sqrt(2.0);
    EXPECT_LT(angle(faceToDirection(Format::OctahedralEqualArea, 0, 0.875, 0.875), fromOctahedralFrame(Vec3d(xy, xy, -0.75))),
              1e-15);
}

// The square folds onto itself: (u, -e) is (1 - u, e), (-e, v) is (e, 1 - v), and the
// corners are one point, so the mapping is continuous across every edge.
TEST(Octahedral, EdgesFoldOntoThemselvesMirrored) {
    for (Format f : kOctahedral)
        for (double t = 0.0; t <= 1.0; t += 1.0 / 64) {
            const double e = 1e-9;
            auto d = [&](double u, double v) { return faceToDirection(f, 0, u, v); };
            EXPECT_LT(angle(d(t, 0.0), d(1 - t, 0.0)), 1e-15) << toString(f) << " " << t;
            EXPECT_LT(angle(d(t, 1.0), d(1 - t, 1.0)), 1e-15) << toString(f) << " " << t;
            EXPECT_LT(angle(d(0.0, t), d(0.0, 1 - t)), 1e-15) << toString(f) << " " << t;
            EXPECT_LT(angle(d(1.0, t), d(1.0, 1 - t)), 1e-15) << toString(f) << " " << t;
            EXPECT_LT(angle(d(t, -e), d(1 - t, e)), 1e-14) << toString(f) << " " << t;
            EXPECT_LT(angle(d(-e, t), d(e, 1 - t)), 1e-14) << toString(f) << " " << t;
            EXPECT_LT(angle(d(t, e), d(t, 0.0)), 1e-8) << toString(f) << " " << t;  // continuous inside
        }
}

// Every texel of the equal-area map has 4 pi / N^2 (the Jacobian is the constant 4 pi), and
// numerical integration of the mapping agrees (support/texel_integration.h).
TEST(Octahedral, EqualAreaTexelsAreExactlyFourPiOverNSquared) {
    for (int n : {1, 2, 3, 7, 64, 1000, 65536}) {
        const double expect = 4 * kPiD / (double(n) * double(n));
        for (int y : {0, n / 3, n / 2, n - 1})
            for (int x : {0, n / 4, n / 2, n - 1})
                EXPECT_NEAR(texelSolidAngle(Format::OctahedralEqualArea, Grid::Cell, n, 0, x, y), expect, 4e-16 * expect);
    }
    for (int n : {64, 256}) {
        const SamplingStats s = analyzeSampling(Format::OctahedralEqualArea, n, Grid::Cell);
        EXPECT_LE(s.ratioMaxMin, 1.001) << n;
        EXPECT_NEAR(s.ratioMaxMin, 1.0, 1e-12) << n;
        EXPECT_NEAR(s.totalSolidAngle, 4 * kPiD, 1e-12) << n;
    }
    // Against numerical integration, texels on the folds, the diamond and the axes included.
    for (Grid g : {Grid::Cell, Grid::Node})
        for (int n : {5, 8, 64})
            for (int y = 0; y < n; y += std::max(1, n / 8))
                for (int x = 0; x <= y; ++x) {
                    const double exact = texelSolidAngle(Format::OctahedralEqualArea, g, n, 0, x, y);
                    EXPECT_NEAR(integrateTexel(Format::OctahedralEqualArea, g, n, x, y, 48), exact, 2e-4 * exact)
                        << toString(g) << " " << n << " (" << x << ", " << y << ")";
                }
}

TEST(Octahedral, OctahedralTexelsMatchIntegrationAndTheReference) {
    for (Grid g : {Grid::Cell, Grid::Node})
        for (int n : {1, 2, 3, 5, 8, 64}) {
            long double total = 0;
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) {
                    const double exact = texelSolidAngle(Format::Octahedral, g, n, 0, x, y);
                    total += exact;
                    if (n <= 8 || (x % 7 == 0 && y % 5 == 0)) {
                        EXPECT_NEAR(integrateTexel(Format::Octahedral, g, n, x, y, 48), exact, 2e-4 * exact)
                            << toString(g) << " " << n << " (" << x << ", " << y << ")";
                    }
                    // The 113-bit reference: independent clipping, normalised corners.
                    const double ref = double(reference::texelSolidAngle<reference::Quad>(Format::Octahedral, g, n, x, y));
                    EXPECT_NEAR(exact, ref, 1e-14 * ref) << toString(g) << " " << n << " (" << x << ", " << y << ")";
                }
            EXPECT_NEAR(double(total), 4 * kPiD, 1e-12) << toString(g) << " " << n;
        }
    // Large maps: a few texels, no cancellation (the reference keeps ~70 bits here).
    for (int n : {4097, 65536})
        for (int x : {0, 1, n / 4, n / 2 - 1, n / 2})
            for (int y : {0, n / 2 - x, n / 3}) {
                const double exact = texelSolidAngle(Format::Octahedral, Grid::Cell, n, 0, x, y);
                const double ref = double(reference::texelSolidAngle<reference::Quad>(Format::Octahedral, Grid::Cell, n, x, y));
                EXPECT_NEAR(exact, ref, 1e-14 * ref) << n << " (" << x << ", " << y << ")";
            }
    // The ratio tends to 3 sqrt(3) (face centre over vertex, as for the cube).
    const SamplingStats s = analyzeSampling(Format::Octahedral, 256, Grid::Cell);
    EXPECT_GT(s.ratioMaxMin, 5.0);
    EXPECT_LT(s.ratioMaxMin, 3 * std::sqrt(3.0));
    EXPECT_NEAR(s.totalSolidAngle, 4 * kPiD, 1e-11);
}

// Bilinear and bicubic lookups are continuous across every fold: at a point of an edge the
// two sides (u, e) and (1 - u, e) of the fold, or the four sides of a corner, give the same
// value as e -> 0, on a map of random texels (where a wrong neighbour is a jump of a texel
// difference, ~0.3).
TEST(Octahedral, LookupsAreContinuousAcrossEveryFold) {
    for (Format f : kOctahedral)
        for (int n : {8, 9}) {
            EnvMap m(f, n, 1);
            std::mt19937_64 rng(n);
            std::uniform_real_distribution<float> uni(0.0f, 1.0f);
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) m.face(0).at(x, y)[0] = uni(rng);
            for (Filter filter : {Filter::Bilinear, Filter::Bicubic}) {
                const EnvSampler s(m, filter);
                auto at = [&](double u, double v) {
                    float out[1];
                    s.sample(faceToDirection(f, 0, u, v), out);
                    return double(out[0]);
                };
                const double e = 1e-7;
                double worst = 0;
                for (double t = 0.01; t < 1.0; t += 0.0137) {
                    worst = std::max(worst, std::abs(at(t, e) - at(1 - t, e)));
                    worst = std::max(worst, std::abs(at(t, 1 - e) - at(1 - t, 1 - e)));
                    worst = std::max(worst, std::abs(at(e, t) - at(e, 1 - t)));
                    worst = std::max(worst, std::abs(at(1 - e, t) - at(1 - e, 1 - t)));
                }
                const double c = at(e, e);
                for (double cu : {e, 1 - e})
                    for (double cv : {e, 1 - e}) worst = std::max(worst, std::abs(at(cu, cv) - c));
                // Within e of a fold the reconstruction moves by O(e x texel differences x n).
                EXPECT_LT(worst, 1e-4) << toString(f) << " " << n << " " << toString(filter);
            }
        }
}

// The fold's border texels are the edge's own, mirrored (as cube borders are the
// neighbouring face's texels): fetch beyond each edge and corner.
TEST(Octahedral, BorderTexelsAreTheMirroredEdge) {
    const int n = 6;
    EnvMap m(Format::OctahedralEqualArea, n, 1);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) m.face(0).at(x, y)[0] = float(y * n + x);
    const EnvSampler s(m, Filter::Bicubic);
    auto v = [&](int x, int y) { return *s.fetch(0, x, y); };
    for (int x = 0; x < n; ++x) {
        EXPECT_EQ(v(x, -1), v(n - 1 - x, 0));
        EXPECT_EQ(v(x, -2), v(n - 1 - x, 1));
        EXPECT_EQ(v(x, n), v(n - 1 - x, n - 1));
        EXPECT_EQ(v(-1, x), v(0, n - 1 - x));
        EXPECT_EQ(v(n + 1, x), v(n - 2, n - 1 - x));
    }
    EXPECT_EQ(v(-1, -1), v(n - 1, n - 1));
    EXPECT_EQ(v(n, -1), v(0, n - 1));
    EXPECT_EQ(v(-1, n), v(n - 1, 0));
    EXPECT_EQ(v(n, n), v(0, 0));
}

// cube -> format -> cube on the smooth analytic environment, every format at the cube's texel
// budget (6 x 128^2), bilinear both ways: the octahedral maps' round trip is within a small
// factor of the paraboloid's (the other one-chart-per-hemisphere format).
TEST(Octahedral, CubeRoundTripAtAnEqualTexelBudgetIsComparableToTheParaboloid) {
    const AnalyticEnv env;
    const int cubeSize = 128;
    const EnvMap src = makeAnalytic(Format::Cube, cubeSize, env);
    const std::int64_t budget = texelCount(Format::Cube, cubeSize);
    double maxRel[kAllFormats.size()] = {}, meanRel[kAllFormats.size()] = {};
    for (Format f : kAllFormats) {
        ConvertOptions o;
        o.to = f;
        o.size = sizeForBudget(f, budget);
        const EnvMap mid = convert(src, o);
        ConvertOptions back;
        back.to = Format::Cube;
        back.size = cubeSize;
        const EnvMap out = convert(mid, back);
        long n = 0;
        for (int fc = 0; fc < 6; ++fc)
            for (int y = 0; y < cubeSize; ++y)
                for (int x = 0; x < cubeSize; ++x) {
                    const Vec3d d = faceToDirection(Format::Cube, fc, (x + 0.5) / cubeSize, (y + 0.5) / cubeSize);
                    if (f == Format::Sphere && d.z < -0.8) continue;  // the sphere map's singular rim (test_convert.cpp)
                    for (int k = 0; k < 3; ++k) {
                        const double truth = env(d, k), rel = std::abs(out.face(fc).at(x, y)[k] - truth) / std::abs(truth);
                        maxRel[int(f)] = std::max(maxRel[int(f)], rel);
                        meanRel[int(f)] += rel;
                        ++n;
                    }
                }
        meanRel[int(f)] /= double(n);
        std::printf("  %-22s size %4d (%7lld texels): max rel %.3g, mean rel %.3g\n", std::string(toString(f)).c_str(), o.size,
                    (long long)texelCount(f, o.size), maxRel[int(f)], meanRel[int(f)]);
    }
    const double pMax = maxRel[int(Format::Paraboloid)], pMean = meanRel[int(Format::Paraboloid)];
    for (Format f : kOctahedral) {
        EXPECT_LT(maxRel[int(f)], 2.0 * pMax) << toString(f);
        EXPECT_LT(meanRel[int(f)], 2.0 * pMean) << toString(f);
    }
}
