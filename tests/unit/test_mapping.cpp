// Properties of the four mappings (envmap/mapping/*.h): round trips, the OpenGL cube table,
// the OpenEXR lat-long formulas, the sphere map's singular rim and the paraboloid's seam.
#include "support/directions.h"
#include <envmap/envmap.h>
#include <envmap/mapping/cube.h>
#include <envmap/mapping/latlong.h>
#include <envmap/mapping/paraboloid.h>
#include <envmap/mapping/sphere.h>

#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <random>
#include <vector>

using namespace envmap;
using envmap::test::angleBetween;

namespace {

// 10^6 uniformly distributed directions plus the hard ones.
std::vector<Vec3d> testDirections(std::size_t random = 1000000) {
    std::vector<Vec3d> dirs;
    std::mt19937_64 rng(12345);
    std::normal_distribution<double> n(0.0, 1.0);
    for (std::size_t i = 0; i < random; ++i) {
        Vec3d d(n(rng), n(rng), n(rng));
        dirs.push_back(glm::normalize(d));
    }
    // Axes, face edges (|a| = |b|), corners (|x| = |y| = |z|), poles, the lat-long seam.
    for (int a = 0; a < 3; ++a)
        for (double s : {1.0, -1.0}) {
            Vec3d d(0.0);
            d[a] = s;
            dirs.push_back(d);
        }
    for (double x : {-1.0, 0.0, 1.0})
        for (double y : {-1.0, 0.0, 1.0})
            for (double z : {-1.0, 0.0, 1.0})
                if (x || y || z) dirs.push_back(glm::normalize(Vec3d(x, y, z)));
    for (double e : {1e-3, 1e-6, 1e-9, 1e-12, 1e-15}) {
        dirs.push_back(glm::normalize(Vec3d(e, 1.0, 0.0)));       // near the north pole
        dirs.push_back(glm::normalize(Vec3d(0.0, -1.0, e)));      // near the south pole
        dirs.push_back(glm::normalize(Vec3d(e, 0.3, -1.0)));      // just off the seam
        dirs.push_back(glm::normalize(Vec3d(-e, 0.3, -1.0)));
        dirs.push_back(glm::normalize(Vec3d(1.0, 1.0 - e, 0.2)));  // just off a cube edge
        dirs.push_back(glm::normalize(Vec3d(e, e, -1.0)));         // near the sphere map's back direction
        dirs.push_back(glm::normalize(Vec3d(-e, 0.0, -1.0)));
        dirs.push_back(glm::normalize(Vec3d(0.6, 0.8, e)));        // near the paraboloid seam
        dirs.push_back(glm::normalize(Vec3d(0.6, -0.8, -e)));
    }
    dirs.push_back(Vec3d(0.0, 0.3, -1.0));   // exactly on the seam (x = +0)
    dirs.push_back(Vec3d(-0.0, 0.3, -1.0));  // (x = -0)
    dirs.push_back(Vec3d(0.6, 0.8, 0.0));    // exactly on the paraboloid seam
    return dirs;
}

// Directions whose angle to the sphere map's singular direction -Z is below this are skipped
// in the sphere round trip: near the rim a unit step in (u, v) is 1/cos(theta/2) radians
// (see docs/conventions.md), so 1e-6 rad would need (u, v) exact to 1e-13 there.
constexpr double kSphereRimSkip = 1e-6;

}  // namespace

TEST(Mapping, CubeRoundTripDirectionToFaceToDirection) {
    double worst = 0;
    for (const Vec3d& d : testDirections()) {
        const FaceUV<double> p = cube::toFace(d);
        ASSERT_GE(p.face, 0);
        ASSERT_LT(p.face, 6);
        ASSERT_TRUE(cube::inDomain(p.u, p.v)) << p.u << " " << p.v;
        worst = std::max(worst, angleBetween(d, cube::toDirection(p.face, p.u, p.v)));
    }
    EXPECT_LT(worst, 1e-12);  // double arithmetic: the requirement is 1e-6 rad
}

TEST(Mapping, LatLongRoundTripDirectionToFaceToDirection) {
    double worst = 0;
    for (const Vec3d& d : testDirections()) {
        const FaceUV<double> p = latlong::toFace(d);
        ASSERT_TRUE(latlong::inDomain(p.u, p.v));
        worst = std::max(worst, angleBetween(d, latlong::toDirection(p.u, p.v)));
    }
    EXPECT_LT(worst, 1e-12);
}

TEST(Mapping, SphereRoundTripDirectionToFaceToDirection) {
    double worst = 0;
    for (const Vec3d& d : testDirections()) {
        if (angleBetween(d, Vec3d(0, 0, -1)) < kSphereRimSkip) continue;
        const FaceUV<double> p = sphere::toFace(d);
        ASSERT_TRUE(std::isfinite(p.u) && std::isfinite(p.v));
        worst = std::max(worst, angleBetween(d, sphere::toDirection(p.u, p.v)));
    }
    EXPECT_LT(worst, 1e-6);
}

TEST(Mapping, ParaboloidRoundTripDirectionToFaceToDirection) {
    double worst = 0;
    for (const Vec3d& d : testDirections()) {
        const FaceUV<double> p = paraboloid::toFace(d);
        ASSERT_TRUE(paraboloid::inDomain(p.u, p.v)) << d.x << " " << d.y << " " << d.z;
        worst = std::max(worst, angleBetween(d, paraboloid::toDirection(p.face, p.u, p.v)));
    }
    EXPECT_LT(worst, 1e-12);
}

// uv -> direction -> uv on a dense grid of each domain (boundaries included).
TEST(Mapping, UvRoundTripInsideEveryDomain) {
    const int n = 257;
    double cubeErr = 0, llErr = 0, sphErr = 0, parErr = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const double u = double(i) / (n - 1), v = double(j) / (n - 1);
            for (int f = 0; f < 6; ++f) {
                const auto p = cube::toFace(cube::toDirection(f, u, v));
                // On an edge two faces hold the same direction; compare directions there.
                if (p.face == f) cubeErr = std::max({cubeErr, std::abs(p.u - u), std::abs(p.v - v)});
                else ASSERT_TRUE(i == 0 || j == 0 || i == n - 1 || j == n - 1);
            }
            if (j > 0 && j < n - 1 && i > 0 && i < n - 1) {  // poles and seam are many-to-one
                const auto p = latlong::toFace(latlong::toDirection(u, v));
                llErr = std::max({llErr, std::abs(p.u - u), std::abs(p.v - v)});
            }
            const Vec2d disk = sphere::toDisk(u, v);
            const double rho2 = disk.x * disk.x + disk.y * disk.y;
            if (rho2 < 0.999) {  // strictly inside: the rim is one direction
                const auto p = sphere::toFace(sphere::toDirection(u, v));
                sphErr = std::max({sphErr, std::abs(p.u - u), std::abs(p.v - v)});
            }
            if (rho2 < 1.0)
                for (int h = 0; h < 2; ++h) {
                    const auto p = paraboloid::toFace(paraboloid::toDirection(h, u, v));
                    EXPECT_EQ(p.face, h);
                    parErr = std::max({parErr, std::abs(p.u - u), std::abs(p.v - v)});
                }
        }
    EXPECT_LT(cubeErr, 1e-14);
    EXPECT_LT(llErr, 1e-14);
    EXPECT_LT(sphErr, 1e-9);
    EXPECT_LT(parErr, 1e-14);
}

// OpenGL 4.5 core, table 8.19, checked at face centres and corners.
TEST(Mapping, CubeFaceTableMatchesOpenGLSpec) {
    struct Row { Vec3d dir; int face; };
    const Row centres[] = {{{1, 0, 0}, cube::PosX}, {{-1, 0, 0}, cube::NegX}, {{0, 1, 0}, cube::PosY},
                           {{0, -1, 0}, cube::NegY}, {{0, 0, 1}, cube::PosZ}, {{0, 0, -1}, cube::NegZ}};
    for (const auto& r : centres) {
        const auto p = cube::toFace(r.dir);
        EXPECT_EQ(p.face, r.face);
        EXPECT_DOUBLE_EQ(p.u, 0.5);
        EXPECT_DOUBLE_EQ(p.v, 0.5);
    }
    // (s, t) = (0, 0) is the first texel of the first stored row. From the table:
    //   +X: sc = -rz, tc = -ry  -> (0,0) at rz = +1, ry = +1
    //   -X: sc = +rz, tc = -ry  -> rz = -1, ry = +1
    //   +Y: sc = +rx, tc = +rz  -> rx = -1, rz = -1
    //   -Y: sc = +rx, tc = -rz  -> rx = -1, rz = +1
    //   +Z: sc = +rx, tc = -ry  -> rx = -1, ry = +1
    //   -Z: sc = -rx, tc = -ry  -> rx = +1, ry = +1
    const Vec3d corner00[6] = {{1, 1, 1}, {-1, 1, -1}, {-1, 1, -1}, {-1, -1, 1}, {-1, 1, 1}, {1, 1, -1}};
    const Vec3d corner11[6] = {{1, -1, -1}, {-1, -1, 1}, {1, 1, 1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, -1}};
    for (int f = 0; f < 6; ++f) {
        EXPECT_NEAR(angleBetween(cube::toDirection(f, 0.0, 0.0), glm::normalize(corner00[f])), 0.0, 1e-15) << f;
        EXPECT_NEAR(angleBetween(cube::toDirection(f, 1.0, 1.0), glm::normalize(corner11[f])), 0.0, 1e-15) << f;
        // Just inside the corner the major axis is unambiguous: the table's (s, t) follows.
        const Vec3d inside = cube::toDirection(f, 0.01, 0.01);
        const auto p = cube::toFace(inside);
        EXPECT_EQ(p.face, f);
        EXPECT_NEAR(p.u, 0.01, 1e-14);
        EXPECT_NEAR(p.v, 0.01, 1e-14);
    }
}

// The formulas of OpenEXR's LatLongMap (ImfEnvmap.cpp), restated independently.
TEST(Mapping, LatLongMatchesOpenEXRLatLongMap) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    for (int i = 0; i < 10000; ++i) {
        const double u = uni(rng), v = uni(rng);
        // OpenEXR: latitude = -pi (y/(h-1) - 1/2), longitude = -2 pi (x/(w-1) - 1/2)
        const double lat = -kPi<double> * (v - 0.5), lon = -2 * kPi<double> * (u - 0.5);
        const Vec3d exr(std::sin(lon) * std::cos(lat), std::sin(lat), std::cos(lon) * std::cos(lat));
        EXPECT_NEAR(angleBetween(latlong::toDirection(u, v), exr), 0.0, 1e-14);
    }
    // Image centre is +Z, top is +Y, u = 1/4 is +X (left of centre: reads unmirrored from inside).
    EXPECT_NEAR(angleBetween(latlong::toDirection(0.5, 0.5), {0, 0, 1}), 0, 1e-15);
    EXPECT_NEAR(angleBetween(latlong::toDirection(0.25, 0.5), {1, 0, 0}), 0, 1e-15);
    EXPECT_NEAR(angleBetween(latlong::toDirection(0.3, 0.0), {0, 1, 0}), 0, 1e-15);
    // Node grid: texel centres of the first row and column lie on the pole and the seam.
    EXPECT_DOUBLE_EQ(gridCentre<double>(Grid::Node, 0, 512), 0.0);
    EXPECT_DOUBLE_EQ(gridCentre<double>(Grid::Node, 511, 512), 1.0);
    EXPECT_DOUBLE_EQ(gridCentre<double>(Grid::Cell, 0, 512), 0.5 / 512);
}

// GL_SPHERE_MAP (OpenGL 2.1, 2.11.4): s = rx/m + 1/2, t = ry/m + 1/2, m = 2 sqrt(rx^2+ry^2+(rz+1)^2).
TEST(Mapping, SphereMatchesGLSphereMapAndNotTheSeed) {
    std::mt19937_64 rng(3);
    std::normal_distribution<double> n(0.0, 1.0);
    int seedWouldLeave = 0;
    for (int i = 0; i < 10000; ++i) {
        const Vec3d r = glm::normalize(Vec3d(n(rng), n(rng), n(rng)));
        const double m = 2.0 * std::sqrt(r.x * r.x + r.y * r.y + (r.z + 1) * (r.z + 1));
        const double s = r.x / m + 0.5, t = r.y / m + 0.5;
        const auto p = sphere::toFace(r);
        EXPECT_NEAR(p.u, s, 1e-12);
        EXPECT_NEAR(p.v, 1.0 - t, 1e-12);  // v runs down the stored image: v = 1 - t
        // m without the factor 2 (a common slip) sends many directions outside [0, 1].
        const double mSeed = m / 2, sSeed = r.x / mSeed + 0.5;
        seedWouldLeave += (sSeed < 0 || sSeed > 1);
    }
    EXPECT_GT(seedWouldLeave, 1000);
    // Reflecting the view ray (0,0,-1) off the sphere normal at disk point (X, Y).
    for (double X : {-0.9, -0.3, 0.0, 0.5, 0.7})
        for (double Y : {-0.4, 0.0, 0.6}) {
            if (X * X + Y * Y >= 1) continue;
            const Vec3d nrm(X, Y, std::sqrt(1 - X * X - Y * Y));
            const Vec3d viewRay(0, 0, -1);
            const Vec3d refl = viewRay - 2.0 * glm::dot(nrm, viewRay) * nrm;
            EXPECT_NEAR(angleBetween(sphere::toDirection((X + 1) / 2, (1 - Y) / 2), refl), 0, 1e-14);
        }
}

TEST(Mapping, SphereSingularDirectionGivesTheRimWithoutNaN) {
    const auto p = sphere::toFace(Vec3d(0, 0, -1));
    EXPECT_DOUBLE_EQ(p.u, 1.0);
    EXPECT_DOUBLE_EQ(p.v, 0.5);
    for (double e : {1e-3, 1e-8, 1e-12, 1e-15, 1e-200, 4.9e-324}) {
        for (const Vec3d d : {Vec3d(e, 0, -1), Vec3d(0, -e, -1), Vec3d(e, e, -1), Vec3d(-e, e, -1)}) {
            const auto q = sphere::toFace(d);
            ASSERT_TRUE(std::isfinite(q.u) && std::isfinite(q.v)) << e;
            const Vec2d disk = sphere::toDisk(q.u, q.v);
            const double rho = std::sqrt(disk.x * disk.x + disk.y * disk.y);
            EXPECT_LE(rho, 1.0 + 1e-15);
            EXPECT_GE(rho, 1.0 - e - 1e-15) << std::setprecision(17) << rho << " e=" << e << " d=" << d.x << "," << d.y;  // rho = cos(theta'/2) with theta' ~ e: within e of the rim
            // The rim point keeps the direction's azimuth.
            const double az = std::atan2(d.y, d.x), azMap = std::atan2(disk.y, disk.x);
            EXPECT_NEAR(std::remainder(az - azMap, 2 * kPi<double>), 0.0, 1e-12);
        }
    }
    // Outside the disk toDirection clamps to the rim's direction.
    EXPECT_NEAR(angleBetween(sphere::toDirection(1.0, 1.0), {0, 0, -1}), 0, 1e-15);
    EXPECT_FALSE(sphere::inDomain(0.99, 0.99));
    EXPECT_TRUE(sphere::inDomain(0.5, 0.0));
}

TEST(Mapping, ParaboloidRimsCoincideAndContinuationCrossesOver) {
    // A direction on the equator has the same (u, v) in both halves, on the unit circle.
    for (double a = 0; a < 2 * kPi<double>; a += 0.1) {
        const Vec3d d(std::cos(a), std::sin(a), 0.0);
        const auto f = paraboloid::toFace(d);
        EXPECT_EQ(f.face, paraboloid::Front);  // z = 0 goes front
        const Vec3d back = paraboloid::toDirection(paraboloid::Back, f.u, f.v);
        EXPECT_NEAR(angleBetween(back, d), 0, 1e-14);
        const Vec2d p = paraboloid::toDisk(f.u, f.v);
        EXPECT_NEAR(p.x * p.x + p.y * p.y, 1.0, 1e-14);
    }
    // Outside the disk the front image continues into the back hemisphere, landing at radius 1/rho.
    const Vec3d c = paraboloid::toDirection(paraboloid::Front, 1.0, 0.5 - 0.3);  // X = 1, Y = 0.6
    EXPECT_LT(c.z, 0.0);
    const auto b = paraboloid::toFace(c);
    EXPECT_EQ(b.face, paraboloid::Back);
    const Vec2d q = paraboloid::toDisk(b.u, b.v);
    EXPECT_NEAR(std::sqrt(q.x * q.x + q.y * q.y), 1.0 / std::sqrt(1.0 + 0.36), 1e-14);
    // The usual fragment-shader form: frontUV = R.xy / (2 (1 + R.z)) + 0.5 (with t = 1 - v).
    const Vec3d r = glm::normalize(Vec3d(0.3, -0.5, 0.4));
    const auto fr = paraboloid::toFace(r);
    EXPECT_NEAR(fr.u, r.x / (2 * (1 + r.z)) + 0.5, 1e-15);
    EXPECT_NEAR(1.0 - fr.v, r.y / (2 * (1 + r.z)) + 0.5, 1e-15);
}

TEST(Mapping, DegenerateInputsGiveDefinedResults) {
    const double nan = std::nan(""), inf = INFINITY;
    for (const Vec3d d : {Vec3d(0.0), Vec3d(nan, 0, 0), Vec3d(0, inf, 0), Vec3d(-inf, nan, 1), Vec3d(1e-310, 0, 0),
                          Vec3d(1e300, 1e300, -1e300), Vec3d(4.9e-324, -4.9e-324, 4.9e-324)}) {
        for (Format f : kAllFormats) {
            const auto p = directionToFace(f, d);
            EXPECT_TRUE(std::isfinite(p.u) && std::isfinite(p.v)) << toString(f);
            EXPECT_GE(p.u, 0.0);
            EXPECT_LE(p.u, 1.0);
            EXPECT_GE(p.v, 0.0);
            EXPECT_LE(p.v, 1.0);
            EXPECT_GE(p.face, 0);
            EXPECT_LT(p.face, faceCount(f));
        }
    }
    // Denormal and huge non-normalised inputs map like their normalised versions.
    const auto tiny = cube::toFace(Vec3d(3e-310, 1e-310, -2e-310));
    const auto unit = cube::toFace(glm::normalize(Vec3d(3, 1, -2)));
    EXPECT_EQ(tiny.face, unit.face);
    EXPECT_NEAR(tiny.u, unit.u, 1e-9);
    const auto sTiny = sphere::toFace(Vec3d(3e-310, 1e-310, -2e-310));
    const auto sUnit = sphere::toFace(Vec3d(3, 1, -2));
    EXPECT_NEAR(sTiny.u, sUnit.u, 1e-12);
    EXPECT_NEAR(sTiny.v, sUnit.v, 1e-12);
}

TEST(Mapping, FloatAndDoubleAgree) {
    std::mt19937 rng(11);
    std::normal_distribution<float> n(0.0f, 1.0f);
    for (int i = 0; i < 100000; ++i) {
        const Vec3f df(n(rng), n(rng), n(rng));
        const Vec3d dd(df);
        for (Format f : {Format::Cube, Format::LatLong, Format::Paraboloid}) {
            FaceUV<float> pf;
            if (f == Format::Cube) pf = cube::toFace(df);
            else if (f == Format::LatLong) pf = latlong::toFace(df);
            else pf = paraboloid::toFace(df);
            const auto pd = directionToFace(f, dd);
            if (pf.face != pd.face) continue;  // ties at an edge may round either way
            if (f == Format::LatLong && std::abs(pd.u - 0.0) < 1e-6) continue;  // seam wraps
            if (f == Format::LatLong && std::abs(pd.u - 1.0) < 1e-6) continue;
            EXPECT_NEAR(pf.u, pd.u, 2e-6);
            EXPECT_NEAR(pf.v, pd.v, 2e-6);
        }
    }
}
