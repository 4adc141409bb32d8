// Stiff and extreme cases, mappings: every stiff direction (singular points, seams, ties,
// denormal, huge, zero and non-finite inputs) through the float and double mapping templates
// and the GLSL mirror, within its error bound against a long-double evaluation of the same
// templates. The cases are support/stability_cases.h; docs/stability.md tabulates them
// (`envmap-bench stability-report`).
#include "support/stability_cases.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace envmap {

using namespace stability;

// ---------------------------------------------------------------------------------------------
// Mappings

TEST(StabilityMapping, EveryStiffDirectionGivesAnInRangeResultWithinItsErrorBound) {
    for (const MappingRow& r : evaluateMappings(false)) {
        SCOPED_TRACE(r.caseName + " / " + std::string(toString(r.format)));
        EXPECT_TRUE(inRange(r.format, r.resultF.face, r.resultF.u, r.resultF.v)) << r.resultF.u << " " << r.resultF.v;
        EXPECT_TRUE(inRange(r.format, r.resultD.face, r.resultD.u, r.resultD.v)) << r.resultD.u << " " << r.resultD.v;
        if (r.degenerate) {
            EXPECT_EQ(r.resultF.face, 0);
            EXPECT_EQ(r.resultF.u, 0.5f);
            EXPECT_EQ(r.resultF.v, 0.5f);
            EXPECT_EQ(r.resultD.face, 0);
            EXPECT_EQ(r.resultD.u, 0.5);
            EXPECT_EQ(r.resultD.v, 0.5);
            continue;
        }
        EXPECT_LE(r.errF, r.boundF) << "float";
        EXPECT_LE(r.errD, r.boundD) << "double";
    }
}

template <class T> class StabilityTyped : public testing::Test {};
using Scalars = testing::Types<float, double>;
TYPED_TEST_SUITE(StabilityTyped, Scalars);

TYPED_TEST(StabilityTyped, TiesGoToXThenYThenZ) {
    using T = TypeParam;
    for (T sx : {T(-1), T(1)})
        for (T sy : {T(-1), T(1)})
            for (T sz : {T(-1), T(1)}) {
                const FaceUV<T> corner = cube::toFace(Vec3<T>(sx, sy, sz));
                EXPECT_EQ(corner.face, sx > 0 ? cube::PosX : cube::NegX);
                EXPECT_TRUE(corner.u == T(0) || corner.u == T(1));
                EXPECT_TRUE(corner.v == T(0) || corner.v == T(1));
                EXPECT_EQ(cube::toFace(Vec3<T>(T(0), sy, sz)).face, sy > 0 ? cube::PosY : cube::NegY);
                EXPECT_EQ(cube::toFace(Vec3<T>(sx, T(0), sz)).face, sx > 0 ? cube::PosX : cube::NegX);
                // Scaled far down and up: the same ties.
                const T tiny = std::numeric_limits<T>::denorm_min(), huge = std::numeric_limits<T>::max();
                EXPECT_EQ(cube::toFace(Vec3<T>(sx * tiny, sy * tiny, sz * tiny)).face, corner.face);
                EXPECT_EQ(cube::toFace(Vec3<T>(sx * huge, sy * huge, sz * huge)).face, corner.face);
            }
}

TYPED_TEST(StabilityTyped, LatLongSeamAndPoles) {
    using T = TypeParam;
    EXPECT_EQ(latlong::toFace(Vec3<T>(T(0), T(0.3), T(-1))).u, T(0));
    EXPECT_EQ(latlong::toFace(Vec3<T>(T(-0.0), T(0.3), T(-1))).u, T(1));
    const FaceUV<T> n = latlong::toFace(Vec3<T>(T(0), T(5), T(0))), s = latlong::toFace(Vec3<T>(T(0), T(-1e-30), T(0)));
    EXPECT_EQ(n.u, T(0.5));
    EXPECT_EQ(n.v, T(0));
    EXPECT_EQ(s.u, T(0.5));
    EXPECT_EQ(s.v, T(1));
    // Both seam edges reconstruct the same direction.
    const Vec3<T> a = latlong::toDirection<T>(T(0), T(0.4)), b = latlong::toDirection<T>(T(1), T(0.4));
    EXPECT_LT(glm::length(a - b), 8 * std::numeric_limits<T>::epsilon());
}

TYPED_TEST(StabilityTyped, SphereBackDirectionAndWithin1e12OfIt) {
    using T = TypeParam;
    const FaceUV<T> back = sphere::toFace(Vec3<T>(T(0), T(0), T(-1)));
    EXPECT_EQ(back.u, T(1));
    EXPECT_EQ(back.v, T(0.5));
    for (const Vec3<T> d : {Vec3<T>(T(1e-12), T(0), T(-1)), Vec3<T>(T(0), T(-1e-12), T(-1)),
                            Vec3<T>(T(-1e-12), T(1e-12), T(-1)), Vec3<T>(std::numeric_limits<T>::denorm_min(), T(0), T(-1))}) {
        const FaceUV<T> p = sphere::toFace(d);
        ASSERT_TRUE(std::isfinite(p.u) && std::isfinite(p.v));
        const Vec2<T> q = sphere::toDisk(p.u, p.v);
        const T rho = std::sqrt(q.x * q.x + q.y * q.y);
        EXPECT_LE(rho, T(1) + 2 * std::numeric_limits<T>::epsilon());
        EXPECT_GE(rho, T(1) - T(2e-12) - 2 * std::numeric_limits<T>::epsilon());
        // The rim point keeps the azimuth (the rim is one direction, but the limit is continuous
        // along each azimuth: the sampler's rim blend relies on it).
        EXPECT_NEAR(std::remainder(std::atan2(q.y, q.x) - std::atan2(d.y, d.x), T(2) * kPi<T>), T(0),
                    8 * std::numeric_limits<T>::epsilon());
    }
}

TYPED_TEST(StabilityTyped, ParaboloidSeamHalvesMeet) {
    using T = TypeParam;
    for (T a = T(0); a < T(6.28); a += T(0.37)) {
        const T e = T(1e-9);
        const FaceUV<T> f = paraboloid::toFace(Vec3<T>(std::cos(a), std::sin(a), e));
        const FaceUV<T> b = paraboloid::toFace(Vec3<T>(std::cos(a), std::sin(a), -e));
        const FaceUV<T> z = paraboloid::toFace(Vec3<T>(std::cos(a), std::sin(a), T(-0.0)));
        EXPECT_EQ(f.face, paraboloid::Front);
        EXPECT_EQ(b.face, paraboloid::Back);
        EXPECT_EQ(z.face, paraboloid::Front);
        EXPECT_NEAR(f.u, b.u, T(2e-9) + 4 * std::numeric_limits<T>::epsilon());
        EXPECT_NEAR(f.v, b.v, T(2e-9) + 4 * std::numeric_limits<T>::epsilon());
        const Vec2<T> p = paraboloid::toDisk(f.u, f.v);
        EXPECT_NEAR(std::sqrt(p.x * p.x + p.y * p.y), T(1), T(2e-9) + 8 * std::numeric_limits<T>::epsilon());
    }
}

// Inverse mappings on the boundaries of every domain (and outside the disks): unit, finite.
TYPED_TEST(StabilityTyped, ToDirectionOnEveryBoundaryIsAFiniteUnitVector) {
    using T = TypeParam;
    const T edge[] = {T(0), std::numeric_limits<T>::denorm_min(), std::numeric_limits<T>::epsilon(), T(0.5),
                      std::nextafter(T(1), T(0)), T(1)};
    const T outside[] = {T(-0.25), T(1.25), T(-1), T(2)};
    for (Format f : kFormats)
        for (int face = 0; face < faceCount(f); ++face) {
            std::vector<std::pair<T, T>> pts;
            for (T u : edge)
                for (T v : edge) pts.push_back({u, v});
            if (isDisk(f))
                for (T u : outside)
                    for (T v : edge) pts.push_back({u, v});
            for (auto [u, v] : pts) {
                const Vec3<T> d = toDirectionT<T>(f, face, u, v);
                ASSERT_TRUE(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z))
                    << toString(f) << " " << u << " " << v;
                EXPECT_NEAR(glm::length(Vec3<double>(d)), 1.0, 8 * std::numeric_limits<T>::epsilon())
                    << toString(f) << " " << u << " " << v;
            }
        }
}

// Found by these tests (fixed in f75e55b): hypot(x, z) of the raw vector overflowed for
// components near the largest finite value (latitude of (max, max, max) 0 instead of 35.26
// degrees) and kept too few bits for denormal ones (45 degrees for denorm_min).
TYPED_TEST(StabilityTyped, LatLongHugeAndDenormalComponentsKeepTheirLatitude) {
    using T = TypeParam;
    const T m = std::numeric_limits<T>::max(), d = std::numeric_limits<T>::denorm_min();
    const FaceUV<T> unit = latlong::toFace(Vec3<T>(T(1), T(1), T(1)));
    EXPECT_NEAR(latlong::toFace(Vec3<T>(m, m, m)).v, unit.v, 4 * std::numeric_limits<T>::epsilon());
    EXPECT_NEAR(latlong::toFace(Vec3<T>(d, d, d)).v, unit.v, 4 * std::numeric_limits<T>::epsilon());
}

#ifdef ENVMAP_HAS_GL
TEST(StabilityGpu, StiffDirectionsOnTheGpuGiveDefinedResultsLikeTheCpu) {
    if (!gpuAvailable()) GTEST_SKIP() << "no GPU context: " << gpuInfo().reason;
    for (const MappingRow& r : evaluateMappings(true)) {
        SCOPED_TRACE(r.caseName + " / " + std::string(toString(r.format)));
        ASSERT_TRUE(r.gpuRun);
        EXPECT_TRUE(inRange(r.format, r.resultGpu.face, r.resultGpu.u, r.resultGpu.v))
            << r.resultGpu.face << " " << r.resultGpu.u << " " << r.resultGpu.v;
        const bool centre = r.resultGpu.face == 0 && r.resultGpu.u == 0.5f && r.resultGpu.v == 0.5f;
        if (r.degenerate) {
            EXPECT_TRUE(centre) << "documented result: the centre of face 0";
            continue;
        }
        if (denormalCase(r.caseName) && centre) continue;  // flushed to zero by the GPU: allowed
        // The GLSL mirrors the float C++; ties between faces are exact comparisons.
        EXPECT_EQ(r.resultGpu.face, r.resultF.face);
        EXPECT_LE(r.errGpu, std::max<LD>(4 * r.boundF, 1e-6L));
    }
}

// The GLSL lat-long prescales by a power of two before hypot, as the C++ does: (max, max, max)
// keeps its latitude (it overflowed envHypot before).
TEST(StabilityGpu, GpuLatLongHugeComponentsKeepTheirLatitude) {
    if (!gpuAvailable()) GTEST_SKIP() << "no GPU context: " << gpuInfo().reason;
    const float m = std::numeric_limits<float>::max();
    const std::vector<float> g = gpuToFace(Format::LatLong, {Vec3f(m, m, m), Vec3f(1, 1, 1)});
    EXPECT_NEAR(g[2], g[6], 1e-6f);
}
#endif

}  // namespace envmap
