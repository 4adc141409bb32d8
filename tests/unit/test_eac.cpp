// The equi-angular cube map (mapping/eac.h): round trips, the relation to the cube's face
// coordinates, values worked by hand, exact texel solid angles against numerical integration
// and the 113-bit reference, the sqrt 2 ratio, lookups continuous across every edge and
// corner, and the round trip at an equal texel budget against the cube's.
#include <envmap/analyze.h>
#include <envmap/convert.h>
#include <envmap/envmap.h>
#include <envmap/formats.h>
#include <envmap/layout.h>
#include <envmap/sampler.h>

#include "solid_angle_reference.h"
#include "support/analytic_env.h"
#include "support/texel_integration.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace envmap;
using envmap::test::AnalyticEnv;
using envmap::test::makeAnalytic;
using envmap::test::integrateTexel;

namespace {

constexpr double kPiD = kPi<double>;

// Random directions plus the cube's hard ones: the axes, edges, corners and points within
// 1e-15 of an edge.
std::vector<Vec3d> hardDirections(std::size_t random) {
    std::vector<Vec3d> dirs;
    std::mt19937_64 rng(5);
    std::normal_distribution<double> n(0.0, 1.0);
    for (std::size_t i = 0; i < random; ++i) dirs.push_back(glm::normalize(Vec3d(n(rng), n(rng), n(rng))));
    for (double x : {-1.0, -0.5, 0.0, 0.5, 1.0})
        for (double y : {-1.0, -0.3, 0.0, 0.3, 1.0})
            for (double z : {-1.0, -0.7, 0.0, 0.7, 1.0})
                if (x != 0 || y != 0 || z != 0) dirs.push_back(glm::normalize(Vec3d(x, y, z)));
    for (double e : {1e-3, 1e-9, 1e-15}) {
        dirs.push_back(glm::normalize(Vec3d(1, 1 - e, 0.2)));
        dirs.push_back(glm::normalize(Vec3d(-1 + e, 0.4, -1)));
        dirs.push_back(glm::normalize(Vec3d(1, 1 - e, 1)));
    }
    return dirs;
}

double angle(const Vec3d& a, const Vec3d& b) { return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)); }

}  // namespace

TEST(Eac, DirectionToFaceToDirectionRoundTripsInDoubleAndFloat) {
    for (const Vec3d& d : hardDirections(20000)) {
        const FaceUV<double> p = eac::toFace(d);
        ASSERT_GE(p.u, 0.0);
        ASSERT_LE(p.u, 1.0);
        ASSERT_GE(p.v, 0.0);
        ASSERT_LE(p.v, 1.0);
        EXPECT_LT(angle(eac::toDirection(p.face, p.u, p.v), d), 4e-16) << d.x << " " << d.y << " " << d.z;
        const FaceUV<float> pf = eac::toFace(Vec3f(d));
        if (pf.face == p.face) {  // a direction on an edge may round to either face in float
            EXPECT_NEAR(pf.u, p.u, 4e-7);
            EXPECT_NEAR(pf.v, p.v, 4e-7);
        }
        EXPECT_LT(angle(Vec3d(eac::toDirection(pf.face, pf.u, pf.v)), d), 6e-7);
    }
}

// The faces are the cube's (same face, GL orientation), with u = (4/pi atan(2 u_cube - 1) + 1) / 2.
TEST(Eac, FacesAreTheCubesWithAngleCoordinates) {
    for (const Vec3d& d : hardDirections(5000)) {
        const FaceUV<double> c = cube::toFace(d), e = eac::toFace(d);
        ASSERT_EQ(e.face, c.face);
        EXPECT_NEAR(e.u, (4 / kPiD * std::atan(2 * c.u - 1) + 1) / 2, 1e-15);
        EXPECT_NEAR(e.v, (4 / kPiD * std::atan(2 * c.v - 1) + 1) / 2, 1e-15);
    }
    // Worked by hand: 22.5 degrees from +Z towards +X is a quarter of the way across the face
    // from its centre (u = 0.75; the cube has tan 22.5 = 0.414, u = 0.707); the face's edges
    // and centre are where the cube's are.
    const double t = kPiD / 8;
    const FaceUV<double> p = eac::toFace(Vec3d(std::sin(t), 0, std::cos(t)));
    EXPECT_EQ(p.face, cube::PosZ);
    EXPECT_NEAR(p.u, 0.75, 1e-15);
    EXPECT_NEAR(p.v, 0.5, 1e-15);
    EXPECT_NEAR(cube::toFace(Vec3d(std::sin(t), 0, std::cos(t))).u, (std::tan(t) + 1) / 2, 1e-15);
    const FaceUV<double> corner = eac::toFace(Vec3d(1, -1, 1));
    EXPECT_EQ(corner.face, cube::PosX);
    EXPECT_DOUBLE_EQ(corner.u, 0.0);
    EXPECT_DOUBLE_EQ(corner.v, 1.0);
    // Equal angles: the directions of texel centres along a face's centre line are pi / 2N apart.
    const int n = 16;
    for (int x = 0; x + 1 < n; ++x)
        EXPECT_NEAR(angle(eac::toDirection(cube::PosZ, (x + 0.5) / n, 0.5), eac::toDirection(cube::PosZ, (x + 1.5) / n, 0.5)),
                    kPiD / (2 * n), 1e-15);
}

// The texel beyond an edge continues the equal-angle spacing: the extended point half a
// texel past the edge is the neighbour's first texel centre along the edge's normal.
TEST(Eac, ExtendedPointContinuesTheAngleAcrossEdges) {
    const int n = 8;
    for (int y = 0; y < n; ++y) {
        const double v = (y + 0.5) / n;
        const FaceUV<double> p = eac::toFace(eac::extendedPoint(cube::PosZ, 1 + 0.5 / n, v));
        EXPECT_EQ(p.face, cube::PosX);
        EXPECT_NEAR(p.u, 0.5 / n, 1e-15);  // +X's u grows towards -Z: its first column
    }
    // Defined (finite, non-zero) far past the edges, as tiny faces' two-texel borders need.
    for (double u : {-1.5, -1.0, -0.5, 1.5, 2.0, 2.5})
        for (double v : {-1.0, 0.5, 2.0}) {
            const Vec3d q = eac::extendedPoint(cube::NegY, u, v);
            EXPECT_TRUE(std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z));
            EXPECT_GT(glm::length(q), 0.0);
        }
}

TEST(Eac, TexelSolidAnglesMatchIntegrationAndTheReference) {
    for (Grid g : {Grid::Cell, Grid::Node})
        for (int n : {1, 2, 3, 5, 8, 64}) {
            long double total = 0;
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) {
                    const double exact = texelSolidAngle(Format::Eac, g, n, 0, x, y);
                    total += 6 * exact;
                    // The same on every face.
                    EXPECT_EQ(texelSolidAngle(Format::Eac, g, n, 5, x, y), exact);
                    if (n <= 8 || (x % 7 == 0 && y % 5 == 0)) {
                        // support/texel_integration.h: converges as O(1/k^2).
                        EXPECT_NEAR(integrateTexel(Format::Eac, g, n, x, y, 64, cube::PosZ), exact, 1e-4 * exact)
                            << toString(g) << " " << n << " (" << x << ", " << y << ")";
                    }
                    const double ref = double(reference::texelSolidAngle<reference::Quad>(Format::Eac, g, n, x, y));
                    EXPECT_NEAR(exact, ref, 1e-14 * ref) << toString(g) << " " << n << " (" << x << ", " << y << ")";
                }
            EXPECT_NEAR(double(total), 4 * kPiD, 1e-12) << toString(g) << " " << n;
        }
    // Large faces: a few texels at the centre, the edges and the corners (the Quad reference
    // cancels ~40 of its 113 bits there, the library's evaluation nothing).
    for (int n : {4097, 65536})
        for (int x : {0, 1, n / 4, n / 2 - 1, n / 2})
            for (int y : {0, n / 3, n / 2, n - 1}) {
                const double exact = texelSolidAngle(Format::Eac, Grid::Cell, n, 0, x, y);
                const double ref = double(reference::texelSolidAngle<reference::Quad>(Format::Eac, Grid::Cell, n, x, y));
                EXPECT_NEAR(exact, ref, 1e-14 * ref) << n << " (" << x << ", " << y << ")";
            }
}

// Largest over smallest texel: sqrt 2 in the limit (face centre over edge middle), below it
// at every finite size and closer as the size grows; the cube's tends to 3 sqrt 3.
TEST(Eac, SolidAngleRatioTendsToSqrtTwo) {
    double previous = 0;
    for (int n : {16, 64, 256, 1024}) {
        const SamplingStats s = analyzeSampling(Format::Eac, n, Grid::Cell);
        EXPECT_NEAR(s.totalSolidAngle, 4 * kPiD, 1e-11);
        EXPECT_LT(s.ratioMaxMin, std::sqrt(2.0)) << n;
        EXPECT_GT(s.ratioMaxMin, previous) << n;
        previous = s.ratioMaxMin;
        // The largest texel is the centre one, the smallest the middle of an edge.
        const double centre = texelSolidAngle(Format::Eac, Grid::Cell, n, 0, n / 2, n / 2);
        const double edge = texelSolidAngle(Format::Eac, Grid::Cell, n, 0, 0, n / 2);
        EXPECT_NEAR(s.maxSolidAngle, centre, 1e-12 * centre);
        EXPECT_NEAR(s.minSolidAngle, edge, 1e-12 * edge);
        const SamplingStats c = analyzeSampling(Format::Cube, n, Grid::Cell);
        EXPECT_GT(c.ratioMaxMin, 3 * s.ratioMaxMin);
    }
    EXPECT_NEAR(previous, std::sqrt(2.0), 2e-3);
    // The density's closed form against the exact texels (its integral over a texel).
    const int n = 512;
    for (int x : {0, 100, 255})
        for (int y : {0, 37, 256}) {
            const double u = (x + 0.5) / n, v = (y + 0.5) / n;
            EXPECT_NEAR(solidAngleDensity(Format::Eac, u, v) / (double(n) * n), texelSolidAngle(Format::Eac, Grid::Cell, n, 0, x, y),
                        2e-5 * texelSolidAngle(Format::Eac, Grid::Cell, n, 0, x, y));
        }
}

// Bilinear lookups across every edge and corner of a map of random texels: the two (three)
// faces give the same value as the direction approaches the edge (corner) from each side, as
// on the cube (where a wrong border texel is a jump of a texel difference, ~0.3).
TEST(Eac, LookupsAreContinuousAcrossEdgesAndCorners) {
    for (Format fmt : {Format::Cube, Format::Eac})
        for (int n : {8, 9}) {
        EnvMap m(fmt, n, 1);
        std::mt19937_64 rng(n);
        std::uniform_real_distribution<float> uni(0.0f, 1.0f);
        for (int f = 0; f < 6; ++f)
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) m.face(f).at(x, y)[0] = uni(rng);
        for (Filter filter : {Filter::Bilinear}) {
            const EnvSampler s(m, filter);
            auto at = [&](const Vec3d& d) {
                float out[1];
                s.sample(d, out);
                return double(out[0]);
            };
            double worst = 0;
            const double e = 1e-8;
            const Vec3d ax[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) {
                    if (i == j) continue;
                    const int k = 3 - i - j;
                    for (double si : {-1.0, 1.0})
                        for (double sj : {-1.0, 1.0})
                            for (double t = -0.95; t < 0.96; t += 0.0731) {  // along the edge
                                const Vec3d onEdge = si * ax[i] + sj * ax[j] + t * ax[k];
                                const Vec3d across = si * ax[i] - sj * ax[j];
                                worst = std::max(worst, std::abs(at(onEdge + e * across) - at(onEdge - e * across)));
                            }
                }
            for (double x : {-1.0, 1.0})
                for (double y : {-1.0, 1.0})
                    for (double z : {-1.0, 1.0}) {
                        const Vec3d c(x, y, z);
                        const double a = at(c + Vec3d(e * x, 0, 0)), b = at(c + Vec3d(0, e * y, 0)), d = at(c + Vec3d(0, 0, e * z));
                        worst = std::max({worst, std::abs(a - b), std::abs(a - d)});
                    }
            EXPECT_LT(worst, 1e-4) << toString(fmt) << n << " " << toString(filter);
        }
    }
}

// The smooth analytic environment sampled at the texel centres of a cube and of an
// equi-angular cube of the same size, then looked up at random directions: the equi-angular
// cube's error is of the cube's order (its worst texels, at the corners, are larger than the
// cube's; its centre texels smaller), with each filter.
TEST(Eac, ReconstructionErrorIsOfTheCubesOrderAtTheSameBudget) {
    const AnalyticEnv env;
    for (Filter filter : {Filter::Nearest, Filter::Bilinear, Filter::Bicubic}) {
        double worst[2] = {}, mean[2] = {};
        const Format formats[2] = {Format::Cube, Format::Eac};
        for (int i = 0; i < 2; ++i) {
            const EnvMap m = makeAnalytic(formats[i], 64, env);
            const EnvSampler s(m, filter);
            std::mt19937_64 rng(1);
            std::normal_distribution<double> nd(0.0, 1.0);
            const int samples = 100000;
            for (int j = 0; j < samples; ++j) {
                const Vec3d d = glm::normalize(Vec3d(nd(rng), nd(rng), nd(rng)));
                float out[3];
                s.sample(d, out);
                for (int k = 0; k < 3; ++k) {
                    const double r = std::abs(out[k] - env(d, k)) / std::abs(env(d, k));
                    mean[i] += r / (3.0 * samples);
                    worst[i] = std::max(worst[i], r);
                }
            }
        }
        std::printf("  %-8s cube worst %.3g mean %.3g; eac worst %.3g mean %.3g\n", std::string(toString(filter)).c_str(), worst[0],
                    mean[0], worst[1], mean[1]);
        EXPECT_GT(worst[1], 0.0);
        EXPECT_LT(worst[1], 2.0 * worst[0]) << toString(filter);
        EXPECT_LT(mean[1], 2.5 * mean[0]) << toString(filter);
    }
}

// ffmpeg's padded 3x2 frame: (3N + 4) x (2N + 8), packing and unpacking are inverse texel
// moves, each face lands in its cell with its orientation, the padding repeats the nearest
// face texel, and a wrong shape is refused with the shape it needed.
TEST(Eac, Eac3x2LayoutIsYouTubesPaddedFrame) {
    const int n = 5;
    EnvMap m(Format::Eac, n, 1);
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) m.face(f).at(x, y)[0] = float(100 * f + 10 * y + x);
    const Image img = packLayout(m, Layout::Eac3x2);
    ASSERT_EQ(img.width(), 3 * n + 4);
    ASSERT_EQ(img.height(), 2 * n + 8);
    const EnvMap back = unpackLayout(img.view(), Format::Eac, Layout::Eac3x2);
    EXPECT_EQ(back.storage().pixels(), m.storage().pixels());
    // +Z in the top middle, mirrored left-right; -Y bottom left, transposed.
    EXPECT_EQ(img.at(2 + n + 0, 2)[0], m.face(cube::PosZ).at(n - 1, 0)[0]);
    EXPECT_EQ(img.at(2 + 1, 2 + n + 4 + 3)[0], m.face(cube::NegY).at(3, 1)[0]);
    EXPECT_EQ(img.at(2 + 2 * n + 4, 2 + n + 4)[0], m.face(cube::PosY).at(0, 4)[0]);  // +Y bottom right, transposed
    // Padding: the image's edge columns and each row's top and bottom rows repeat their neighbour.
    for (int y = 0; y < img.height(); ++y) {
        EXPECT_EQ(img.at(0, y)[0], img.at(1, y)[0]);
        EXPECT_EQ(img.at(1, y)[0], img.at(2, y)[0]);
        EXPECT_EQ(img.at(img.width() - 1, y)[0], img.at(img.width() - 2, y)[0]);
    }
    for (int x = 0; x < img.width(); ++x) {
        EXPECT_EQ(img.at(x, 0)[0], img.at(x, 2)[0]);
        EXPECT_EQ(img.at(x, n + 3)[0], img.at(x, n + 1)[0]);
        EXPECT_EQ(img.at(x, n + 4)[0], img.at(x, n + 6)[0]);
        EXPECT_EQ(img.at(x, 2 * n + 7)[0], img.at(x, 2 * n + 5)[0]);
    }
    const auto d = detectLayout(3 * n + 4, 2 * n + 8, Format::Eac);
    ASSERT_TRUE(d.has_value());
    EXPECT_EQ(d->layout, Layout::Eac3x2);
    EXPECT_FALSE(detectLayout(3 * n + 4, 2 * n + 8).has_value());  // not without --from eac
    const Image wrong(3 * n, 2 * n, 1);
    try {
        unpackLayout(wrong.view(), Format::Eac, Layout::Eac3x2);
        ADD_FAILURE() << "a 3N x 2N image was read as eac3x2";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), Error::Kind::Input);
        EXPECT_NE(std::string(e.what()).find("3N + 4 x 2N + 8"), std::string::npos) << e.what();
    }
    // Only the equi-angular cube has this frame.
    EXPECT_THROW(packLayout(EnvMap(Format::Cube, n, 1), Layout::Eac3x2), Error);
}
