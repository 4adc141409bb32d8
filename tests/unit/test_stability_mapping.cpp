// Stiff and extreme cases (issue 7): the mappings on singular points, seams, ties, denormal,
// huge, zero and non-finite inputs in float, double (and GLSL through the mapping probe), with
// errors against a long-double evaluation of the same templates; continuity of converted
// maps across every cube edge, the seam, the poles and the rims; 1x1 faces and absurd sizes;
// extreme and non-finite texel values through every filter on CPU and GPU; energy totals.
//
// docs/stability.md is generated from here: StabilityReport.WritesTheTable writes it when
// ENVMAP_STABILITY_REPORT names a file (scripts/stability-report) and is skipped otherwise;
// the cases and bounds it reports are those the other tests here assert on every run.
#include "support/analytic_env.h"

#include <envmap/convert.h>
#include <envmap/error.h>
#include <envmap/gpu.h>
#include <envmap/image.h>
#include <envmap/mapping/cube.h>
#include <envmap/mapping/latlong.h>
#include <envmap/mapping/paraboloid.h>
#include <envmap/mapping/solid_angle.h>
#include <envmap/mapping/sphere.h>
#include <envmap/analyze.h>
#include <envmap/sampler.h>

#ifdef ENVMAP_HAS_GL
#include "gpu/context.h"
#include "support/gpu_probe.h"
#endif

#include <gtest/gtest.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace envmap {
namespace {

using LD = long double;
constexpr Format kFormats[] = {Format::Cube, Format::LatLong, Format::Sphere, Format::Paraboloid};

// ---------------------------------------------------------------------------------------------
// The stiff directions. Each is built per scalar type (denormal and huge values differ), with
// what the code does about it (the documented behaviour, from the mapping headers).

struct StiffCase {
    std::string name;
    std::function<Vec3<float>()> f;
    std::function<Vec3<double>()> d;
    std::string what;        // what the code does
    bool degenerate = false;  // zero or non-finite: the documented result is the centre of face 0
};

template <class T> T dmin() { return std::numeric_limits<T>::denorm_min(); }
template <class T> T tmax() { return std::numeric_limits<T>::max(); }
template <class T> T below1() { return std::nextafter(T(1), T(0)); }

#define BOTH(expr) [] { using T = float; return Vec3<T> expr; }, [] { using T = double; return Vec3<T> expr; }

std::vector<StiffCase> stiffCases() {
    const std::string tie = "tie: X before Y before Z (OpenEXR, Mesa)";
    const std::string centre = "not a direction: centre of face 0, (u, v) = (1/2, 1/2)";
    return {
        {"+X axis", BOTH((T(1), T(0), T(0))), "face centre"},
        {"-Y axis, signed zeros (-0, -1, -0)", BOTH((T(-0.0), T(-1), T(-0.0))), "signs of zero only matter on the lat-long seam"},
        {"-Z axis", BOTH((T(0), T(0), T(-1))), "cube face centre; sphere map's singular direction"},
        {"cube edge (1, 1, 0)", BOTH((T(1), T(1), T(0))), tie},
        {"cube edge (0, -1, 1)", BOTH((T(0), T(-1), T(1))), tie},
        {"cube edge (-1, 0, -1)", BOTH((T(-1), T(0), T(-1))), tie},
        {"cube corner (1, 1, 1)", BOTH((T(1), T(1), T(1))), tie + "; u, v exactly 0 or 1"},
        {"cube corner (-1, -1, -1)", BOTH((T(-1), T(-1), T(-1))), tie},
        {"one ulp off an edge (1, 1-ulp, 0.3)", BOTH((T(1), below1<T>(), T(0.3))), "major axis by exact comparison"},
        {"one ulp off an edge (1-ulp, 1, 0.3)", BOTH((below1<T>(), T(1), T(0.3))), "major axis by exact comparison"},
        {"north pole (0, 1, 0)", BOTH((T(0), T(1), T(0))), "lat-long: u = 1/2 (longitude 0, as OpenEXR)"},
        {"south pole, scaled (0, -1e-30, 0)", BOTH((T(0), T(-1e-30), T(0))), "no normalisation needed: atan2 on the raw vector"},
        {"1e-30 from the pole (1e-30, 1, 0)", BOTH((T(1e-30), T(1), T(0))), "lat-long: atan2(y, hypot(x, z)) keeps full precision"},
        {"seam, +0 (0, 0.3, -1)", BOTH((T(0), T(0.3), T(-1))), "lat-long: x = +0 gives u = 0"},
        {"seam, -0 (-0, 0.3, -1)", BOTH((T(-0.0), T(0.3), T(-1))), "lat-long: x = -0 gives u = 1 (same direction)"},
        {"off the seam by denorm_min", BOTH((-dmin<T>(), T(0.3), T(-1))), "lat-long: u within an ulp of 1"},
        {"sphere back (0, 0, -1)", BOTH((T(0), T(0), T(-1))), "sphere: the rim point (u, v) = (1, 1/2)"},
        {"1e-12 from the back (1e-12, 0, -1)", BOTH((T(1e-12), T(0), T(-1))), "sphere: rho = sqrt((1 - z)/2), no cancellation; azimuth kept"},
        {"1e-12 from the back (-1e-12, 1e-12, -1)", BOTH((T(-1e-12), T(1e-12), T(-1))), "sphere: rim point at the direction's azimuth"},
        {"1e-6 from the back (0, 1e-6, -1)", BOTH((T(0), T(1e-6), T(-1))), "sphere: ill-conditioned, |du| ~ |d dir| cos(theta/2)"},
        {"paraboloid seam z = +1e-9", BOTH((T(0.6), T(0.8), T(1e-9))), "paraboloid: front half, on its rim"},
        {"paraboloid seam z = -1e-9", BOTH((T(0.6), T(0.8), T(-1e-9))), "paraboloid: back half, same (u, v) as the front rim"},
        {"paraboloid seam z = -0", BOTH((T(0.6), T(-0.8), T(-0.0))), "paraboloid: z = +-0 goes front"},
        {"denormal (3, 1, -2)*1e-40f / 1e-310", [] { return Vec3<float>(3e-40f, 1e-40f, -2e-40f); },
         [] { return Vec3<double>(3e-310, 1e-310, -2e-310); }, "ratios of denormals are exact; safeNormalize rescales first"},
        {"denorm_min (d, -d, d)", BOTH((dmin<T>(), -dmin<T>(), dmin<T>())),
         "a corner direction: cube compares, sphere/paraboloid rescale, lat-long prescales by a power of two"},
        {"huge (3, 1, -2)*1e37f / 1e300", [] { return Vec3<float>(3e37f, 1e37f, -2e37f); },
         [] { return Vec3<double>(3e300, 1e300, -2e300); }, "no squares of the input: no overflow"},
        {"largest finite (max, max, max)", BOTH((tmax<T>(), tmax<T>(), tmax<T>())),
         "cube compares, sphere/paraboloid rescale, lat-long prescales by a power of two (hypot would overflow)"},
        {"zero (0, 0, 0)", BOTH((T(0), T(0), T(0))), centre, true},
        {"negative zero (-0, -0, -0)", BOTH((T(-0.0), T(-0.0), T(-0.0))), centre, true},
        {"NaN (NaN, 0, 1)", BOTH((std::numeric_limits<T>::quiet_NaN(), T(0), T(1))), centre, true},
        {"all NaN", BOTH((std::numeric_limits<T>::quiet_NaN(), std::numeric_limits<T>::quiet_NaN(),
                         std::numeric_limits<T>::quiet_NaN())), centre, true},
        {"+Inf (0, Inf, 0)", BOTH((T(0), std::numeric_limits<T>::infinity(), T(0))), centre, true},
        {"(-Inf, NaN, 1)", BOTH((-std::numeric_limits<T>::infinity(), std::numeric_limits<T>::quiet_NaN(), T(1))), centre, true},
    };
}
#undef BOTH

template <class T> FaceUV<T> toFaceT(Format f, const Vec3<T>& d) {
    switch (f) {
        case Format::Cube: return cube::toFace(d);
        case Format::LatLong: return latlong::toFace(d);
        case Format::Sphere: return sphere::toFace(d);
        case Format::Paraboloid: return paraboloid::toFace(d);
    }
    return {};
}

template <class T> Vec3<T> toDirectionT(Format f, int face, T u, T v) {
    switch (f) {
        case Format::Cube: return cube::toDirection<T>(face, u, v);
        case Format::LatLong: return latlong::toDirection<T>(u, v);
        case Format::Sphere: return sphere::toDirection<T>(u, v);
        case Format::Paraboloid: return paraboloid::toDirection<T>(face, u, v);
    }
    return {};
}

LD angle(const Vec3<LD>& a, const Vec3<LD>& b) {
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

// Angle between where (face, u, v) points and where the long-double mapping of the same input
// points (both through the long-double inverse, accurate to ~1e-19).
template <class T> LD mappingError(Format f, const Vec3<T>& in, const FaceUV<T>& got) {
    const Vec3<LD> d(in);
    const FaceUV<LD> ref = toFaceT<LD>(f, d);
    return angle(toDirectionT<LD>(f, got.face, LD(got.u), LD(got.v)), toDirectionT<LD>(f, ref.face, ref.u, ref.v));
}

// The float/double error each case may have: a few ulps of the scalar type, times the
// mapping's conditioning there. Only the sphere map is ill-conditioned: near -Z a unit change
// of rho is 2 / cos(theta/2) radians.
template <class T> LD errorBound(Format f, const Vec3<T>& in) {
    const LD eps = std::numeric_limits<T>::epsilon();
    LD k = 1;
    if (f == Format::Sphere) {
        const auto n = safeNormalize(Vec3<LD>(in));
        if (n) k = 2 / std::max(std::sqrt(std::max(LD(0), (1 + n->z) / 2)), std::sqrt(eps));
    }
    return 16 * eps * k;
}

struct MappingRow {
    std::string caseName, what;
    Format format;
    bool degenerate;
    FaceUV<double> resultD;
    FaceUV<float> resultF;
    LD errF = 0, errD = 0, boundF = 0, boundD = 0;
    bool gpuRun = false;
    FaceUV<float> resultGpu;
    LD errGpu = 0;
};

bool inRange(Format f, int face, double u, double v) {
    return face >= 0 && face < faceCount(f) && std::isfinite(u) && std::isfinite(v) && u >= 0 && u <= 1 && v >= 0 &&
           v <= 1;
}

#ifdef ENVMAP_HAS_GL
// The mapping probe (tests/support/gpu_probe.h), MODE 0: toFace.
std::vector<float> gpuToFace(Format f, const std::vector<Vec3f>& dirs) {
    std::vector<float> input(dirs.size() * 4, 1.0f);
    for (std::size_t i = 0; i < dirs.size(); ++i)
        for (int k = 0; k < 3; ++k) input[i * 4 + std::size_t(k)] = dirs[i][k];
    return test::runMappingProbe(f, 0, input, int(dirs.size()), 1);
}
#endif

std::vector<MappingRow> evaluateMappings(bool withGpu) {
    std::vector<MappingRow> rows;
    const auto cases = stiffCases();
    for (Format f : kFormats) {
        std::vector<Vec3f> floats;
        for (const StiffCase& c : cases) {
            MappingRow r{c.name, c.what, f, c.degenerate, {}, {}, 0, 0, 0, 0, false, {}, 0};
            const Vec3f df = c.f();
            const Vec3d dd = c.d();
            r.resultF = toFaceT<float>(f, df);
            r.resultD = toFaceT<double>(f, dd);
            if (!c.degenerate) {
                r.errF = mappingError(f, df, r.resultF);
                r.errD = mappingError(f, dd, r.resultD);
                r.boundF = errorBound(f, df);
                r.boundD = errorBound(f, dd);
            }
            floats.push_back(df);
            rows.push_back(r);
        }
#ifdef ENVMAP_HAS_GL
        if (withGpu && gpuAvailable()) {
            const std::vector<float> g = gpuToFace(f, floats);
            for (std::size_t i = 0; i < floats.size(); ++i) {
                MappingRow& r = rows[rows.size() - floats.size() + i];
                r.gpuRun = true;
                r.resultGpu = {int(g[i * 4]), g[i * 4 + 1], g[i * 4 + 2]};
                if (!r.degenerate) r.errGpu = mappingError(f, floats[i], r.resultGpu);
            }
        }
#else
        (void)withGpu;
#endif
    }
    return rows;
}

// GLSL may flush denormals to zero (mapping/common.glsl): there the centre is accepted.
bool denormalCase(const std::string& name) { return name.find("denorm") != std::string::npos; }

}  // namespace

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
            if (f == Format::Sphere || f == Format::Paraboloid)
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

// ---------------------------------------------------------------------------------------------
// Converted maps are continuous across every cube edge and corner, the lat-long seam and
// poles, the paraboloid rims and the sphere map's rim (its singular direction).

namespace {

struct Path {
    std::string name;
    Vec3d centre, tangent;
};

std::vector<Path> featurePaths() {
    std::vector<Path> p;
    const Vec3d ax[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int i = 0; i < 3; ++i)
        for (int j = i + 1; j < 3; ++j)
            for (double si : {-1.0, 1.0})
                for (double sj : {-1.0, 1.0}) {  // the 12 edges, crossed at their midpoints
                    const Vec3d a = si * ax[i], b = sj * ax[j];
                    p.push_back({"cube edge", glm::normalize(a + b), glm::normalize(a - b)});
                }
    for (double x : {-1.0, 1.0})
        for (double y : {-1.0, 1.0})
            for (double z : {-1.0, 1.0})  // the 8 corners
                p.push_back({"cube corner", glm::normalize(Vec3d(x, y, z)), glm::normalize(Vec3d(-y, x, 0.3 * z))});
    for (double y : {-0.7, 0.0, 0.6}) p.push_back({"lat-long seam", glm::normalize(Vec3d(0, y, -1)), {1, 0, 0}});
    p.push_back({"north pole", {0, 1, 0}, glm::normalize(Vec3d(1, 0, 0.4))});
    p.push_back({"south pole", {0, -1, 0}, glm::normalize(Vec3d(-0.3, 0, 1))});
    for (double a : {0.3, 2.0, 4.1}) p.push_back({"paraboloid rim", {std::cos(a), std::sin(a), 0}, {0, 0, 1}});
    p.push_back({"sphere rim (-Z)", {0, 0, -1}, glm::normalize(Vec3d(1, 0.5, 0))});
    return p;
}

// The largest |change| / step of the bilinear lookup of `m` along the paths (+-0.3 rad).
double worstSlope(const EnvMap& m, const std::vector<Path>& paths, std::string* where = nullptr) {
    const EnvSampler s(m, Filter::Bilinear);
    const double step = 2e-4;
    double worst = 0;
    float prev[4], cur[4];
    for (const Path& p : paths) {
        bool first = true;
        for (double t = -0.3; t <= 0.3; t += step) {
            s.sample(std::cos(t) * p.centre + std::sin(t) * p.tangent, cur);
            if (!first)
                for (int k = 0; k < m.channels(); ++k) {
                    const double slope = std::abs(double(cur[k]) - prev[k]) / step;
                    if (slope > worst) {
                        worst = slope;
                        if (where) *where = p.name;
                    }
                }
            std::memcpy(prev, cur, sizeof prev);
            first = false;
        }
    }
    return worst;
}

}  // namespace

// The smooth analytic environment has |grad| <= ~1.5 per radian. Bilinear reconstruction of
// a converted map steepens it by at most the texel stretch there (<= ~10 near poles and the
// sphere rim, seen as slopes of 5-10); a seam (a jump of one texel difference, ~0.05, in one
// 2e-4 rad step) would be a slope of ~250.
TEST(StabilityContinuity, ConvertedMapsAreContinuousAcrossEdgesSeamPolesAndRims) {
    const AnalyticEnv env;
    const auto paths = featurePaths();
    for (Format from : kFormats)
        for (Format to : kFormats)
            for (Grid g : {Grid::Cell, Grid::Node}) {
                const EnvMap src = makeAnalytic(from, defaultSize(Format::Cube, 24, from), env, 3, g);
                ConvertOptions o;
                o.to = to;
                o.size = defaultSize(Format::Cube, 20, to);
                o.grid = g;
                const EnvMap out = convert(src, o);
                std::string where;
                const double slope = worstSlope(out, paths, &where);
                EXPECT_LT(slope, 25.0) << toString(from) << " -> " << toString(to) << " " << toString(g) << " at " << where;
            }
}

// ---------------------------------------------------------------------------------------------
// Sizes

namespace {
int smallest(Format f) { return f == Format::LatLong ? 2 : 1; }
}  // namespace

// From 1x1 faces (2x1 lat-long) up: every point filter answers every stiff direction with a
// value inside the source's range, and every conversion between tiny maps is finite.
TEST(StabilitySizes, TinyMapsAnswerEveryStiffDirectionWithinTheSourceRange) {
    const AnalyticEnv env;
    for (Format f : kFormats)
        for (Grid g : {Grid::Cell, Grid::Node})
            for (int k = 0; k < 3; ++k) {
                const int n = smallest(f) * (k + 1);
                const EnvMap m = makeAnalytic(f, n, env, 2, g);
                float lo = INFINITY, hi = -INFINITY;
                for (float v : m.storage().pixels()) lo = std::min(lo, v), hi = std::max(hi, v);
                for (Filter filter : {Filter::Nearest, Filter::Bilinear, Filter::Bicubic}) {
                    const EnvSampler s(m, filter);
                    float out[2];
                    for (const StiffCase& c : stiffCases()) {
                        s.sample(c.d(), out);
                        for (float v : out)
                            ASSERT_TRUE(v >= lo * (1 - 1e-6f) && v <= hi * (1 + 1e-6f))
                                << toString(f) << " n=" << n << " " << toString(g) << " " << toString(filter) << " "
                                << c.name << ": " << v;
                    }
                }
                for (Format to : kFormats)
                    for (Filter filter : {Filter::Nearest, Filter::Bilinear, Filter::Bicubic, Filter::Area}) {
                        ConvertOptions o;
                        o.to = to;
                        o.size = smallest(to);
                        o.filter = filter;
                        o.grid = g;
                        const EnvMap out = convert(m, o);
                        for (float v : out.storage().pixels())
                            ASSERT_TRUE(std::isfinite(v) && v >= lo * (1 - 1e-6f) && v <= hi * (1 + 1e-6f))
                                << toString(f) << " -> " << toString(to) << " " << toString(filter) << ": " << v;
                    }
            }
}

// Found by these tests (fixed in f75e55b): when no texel centre of a sphere map lies inside its
// disk (node grid, size 2), the rim mean averaged an empty ring and was 0, so lookups blended
// towards 0, outside the range of the data.
TEST(StabilitySizes, SphereMapWithNoTexelInsideItsDiskStaysInRange) {
    const EnvMap m = makeAnalytic(Format::Sphere, 2, AnalyticEnv(), 1, Grid::Node);
    float lo = INFINITY, hi = -INFINITY, out;
    for (float v : m.storage().pixels()) lo = std::min(lo, v), hi = std::max(hi, v);
    const EnvSampler s(m, Filter::Bilinear);
    for (const StiffCase& c : stiffCases()) {
        s.sample(c.d(), &out);
        EXPECT_TRUE(out >= lo && out <= hi) << c.name << ": " << out << " outside [" << lo << ", " << hi << "]";
    }
}

// Absurd and overflowing sizes are Error(Usage) before anything is allocated (an attempted
// allocation of these sizes would be std::bad_alloc or std::length_error instead).
TEST(StabilitySizes, AbsurdAndOverflowingSizesAreRefusedBeforeAllocation) {
    auto refused = [](const std::function<void()>& f, const std::string& what) {
        try {
            f();
            ADD_FAILURE() << what << ": accepted";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), Error::Kind::Usage) << what;
            EXPECT_FALSE(std::string(e.what()).empty());
        } catch (const std::exception& e) {
            ADD_FAILURE() << what << ": " << e.what() << " instead of Error(Usage)";
        }
    };
    for (Format f : kFormats) {
        for (int size : {INT_MAX, INT_MAX - 1, 1 << 30, 1 << 20, 0, -1, INT_MIN}) {
            const std::string what = std::string(toString(f)) + " size " + std::to_string(size);
            refused([&] { EnvMap m(f, size, 3); }, "EnvMap " + what);
            if (size > 0) {  // ConvertOptions::size <= 0 means "matched to the source"
                ConvertOptions o;
                o.to = f;
                o.size = size;
                refused([&] { (void)convert(EnvMap(Format::Cube, 1, 1), o); }, "convert " + what);
            }
        }
        // analyzeSampling allocates nothing per texel: only sizes faceDims refuses are errors.
        for (int size : {0, -1, INT_MIN}) refused([&] { (void)analyzeSampling(f, size, Grid::Cell); }, "analyzeSampling");
    }
    refused([] { (void)analyzeSampling(Format::LatLong, INT_MAX, Grid::Cell); }, "analyzeSampling odd lat-long");
    refused([] { Image i(INT_MAX, INT_MAX, 4); }, "Image INT_MAX^2");
    refused([] { Image i((1 << 17) + 1, 1 << 17, 1); }, "Image of kMaxPixels + 2^17 pixels");
    refused([] { checkImageSize(std::int64_t(1) << 31, std::int64_t(1) << 31, 3); }, "checkImageSize 2^62");
    refused([] { Image i(1, 1, 0); }, "0 channels");
    refused([] { Image i(1, 1, 5); }, "5 channels");
    // The budget helpers do not overflow either.
    for (Format f : kFormats) {
        const int n = sizeForBudget(f, std::numeric_limits<std::int64_t>::max());
        EXPECT_GT(n, 0) << toString(f);
        EXPECT_GT(texelCount(f, n), 0) << toString(f);
    }
}

// ---------------------------------------------------------------------------------------------
// Extreme values

namespace {

EnvMap constantMap(Format f, int size, float value, int channels = 1, Grid g = Grid::Cell) {
    EnvMap m(f, size, channels, g);
    std::fill(m.storage().pixels().begin(), m.storage().pixels().end(), value);
    return m;
}

struct ValueResult {
    double maxRelDeviation = 0;  // over all outputs, |out - c| / |c|
    bool signKept = true, finite = true;
};

ValueResult constantThrough(Format from, Format to, Filter filter, float c, bool gpu) {
    const EnvMap src = constantMap(from, defaultSize(Format::Cube, 8, from), c);
    ConvertOptions o;
    o.to = to;
    o.size = defaultSize(Format::Cube, 6, to);
    o.filter = filter;
    const EnvMap out = gpu ? convertGpu(src, o) : convert(src, o);
    ValueResult r;
    for (float v : out.storage().pixels()) {
        r.finite &= std::isfinite(v);
        r.signKept &= std::signbit(v) == std::signbit(c) && v != 0.0f;
        r.maxRelDeviation = std::max(r.maxRelDeviation, std::abs(double(v) - c) / std::abs(double(c)));
    }
    return r;
}

const Filter kFilters[] = {Filter::Nearest, Filter::Bilinear, Filter::Bicubic, Filter::Area};

}  // namespace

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

namespace {

// One bad texel in a cube source, at a face corner (where the border tables mix three faces)
// or inside a face; converted with `filter` and `policy`.
struct NanRun {
    EnvMap out;
    std::int64_t nonFinite = 0;
    double maxAngle = 0;  // largest angle from the bad texel to a non-finite output texel
};

EnvMap badSource(float bad, bool corner, float fill = -1) {
    const AnalyticEnv env;
    EnvMap m = makeAnalytic(Format::Cube, 16, env, 1);
    if (fill >= 0) std::fill(m.storage().pixels().begin(), m.storage().pixels().end(), fill);
    m.face(cube::PosZ).at(corner ? 0 : 9, corner ? 0 : 6)[0] = bad;
    return m;
}

Vec3d badDirection(bool corner) {
    return cube::toDirection(cube::PosZ, corner ? 0.5 / 16 : 9.5 / 16, corner ? 0.5 / 16 : 6.5 / 16);
}

NanRun nanRun(float bad, bool corner, Format to, Filter filter, NanPolicy policy, bool gpu) {
    const EnvMap src = badSource(bad, corner);
    ConvertOptions o;
    o.to = to;
    o.size = defaultSize(Format::Cube, 24, to);
    o.filter = filter;
    o.nan = policy;
    NanRun r;
    r.out = gpu ? convertGpu(src, o) : convert(src, o);
    const Vec3d b = badDirection(corner);
    for (int f = 0; f < r.out.faceCount(); ++f)
        for (int y = 0; y < r.out.faceHeight(); ++y)
            for (int x = 0; x < r.out.faceWidth(); ++x)
                if (!std::isfinite(r.out.face(f).at(x, y)[0])) {
                    ++r.nonFinite;
                    const Vec3d d = faceToDirection(to, f, gridCentre<double>(o.grid, x, r.out.faceWidth()),
                                                    gridCentre<double>(o.grid, y, r.out.faceHeight()));
                    r.maxAngle = std::max(r.maxAngle, std::acos(std::clamp(glm::dot(d, b), -1.0, 1.0)));
                }
    return r;
}

// How far (radians) a filter may carry a kept NaN: its tap radius in source texels plus one,
// times the source texel's largest angular size (2/16 rad on a 16-texel cube face), plus the
// output texel's own footprint for the area filter.
double spreadBound(Filter f, Format to) {
    const double srcTexel = 2.0 / 16, outTexel = 2.0 * kPi<double> / (4 * defaultSize(Format::Cube, 24, Format::Cube));
    const double taps = f == Filter::Nearest ? 1 : f == Filter::Bilinear ? 1.5 : 2.5;
    return (taps + 1) * srcTexel + (f == Filter::Area ? 2 * outTexel : 0) + (to == Format::Sphere ? 0.05 : 0);
}

}  // namespace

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

namespace {

// Inside +Z: away from cube edges, the sphere map's rim and the paraboloid seam, where the area
// filter's midpoint rule (not its accumulation) limits the accuracy at tiny output sizes.
const Vec3d kSunFront = glm::normalize(Vec3d(0.2, 0.3, 0.93));

// Integral of channel 0: exact texel solid angles, long-double sum.
LD energyOf(const EnvMap& m) {
    LD e = 0;
    for (int f = 0; f < m.faceCount(); ++f)
        for (int y = 0; y < m.faceHeight(); ++y)
            for (int x = 0; x < m.faceWidth(); ++x)
                e += LD(texelSolidAngle(m.format(), m.grid(), m.size(), f, x, y)) * m.face(f).at(x, y)[0];
    return e;
}

}  // namespace

TEST(StabilityEnergy, MillionToOneRangeKeepsItsTotalAtSmallAndLargeSizes) {
    AnalyticEnv env;
    env.lobePeak = 1e6;  // peak / background ~ 1e6
    env.lobeWidthDeg = 2;
    env.lobeDir = kSunFront;
    const EnvMap src = makeAnalytic(Format::LatLong, 2048, env, 1);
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

// ---------------------------------------------------------------------------------------------
// docs/stability.md

namespace {

std::string sci(LD v) {
    if (v == 0) return "0";
    std::ostringstream s;
    s << std::setprecision(2) << std::scientific << double(v);
    return s.str();
}

std::string uvText(int face, double u, double v, Format f) {
    std::ostringstream s;
    s << std::setprecision(7);
    if (faceCount(f) > 1) s << (f == Format::Cube ? std::string(cube::faceName(face)) : face ? "back" : "front") << " ";
    s << "(" << u << ", " << v << ")";
    return s.str();
}

std::string escape(std::string s) {
    std::string r;
    for (char c : s) r += c == '|' ? std::string("\\|") : std::string(1, c);
    return r;
}

}  // namespace

TEST(StabilityReport, WritesTheTable) {
    const char* path = std::getenv("ENVMAP_STABILITY_REPORT");
    if (!path || !*path)
        GTEST_SKIP() << "writes docs/stability.md when ENVMAP_STABILITY_REPORT names a file (scripts/stability-report); "
                        "the rows are asserted by the Stability* tests above";
    const bool gpu = gpuAvailable();
    const std::vector<MappingRow> rows = evaluateMappings(gpu);
    std::ostringstream md;
    md << "# Numerical stability on stiff and extreme cases\n\n"
          "Generated by `scripts/stability-report` (the test `StabilityReport.WritesTheTable` in "
          "`tests/unit/test_stability.cpp`, run with `ENVMAP_STABILITY_REPORT=docs/stability.md`); do not edit by hand. "
          "The same cases and bounds are asserted by the `Stability*` tests on every test run; the defects "
          "they found were fixed in f75e55b and are tested (lat-long latitude of huge/denormal components, cube corner "
          "overflow near FLT_MAX, sphere rim mean of maps with no texel inside the disk, GPU bicubic NaN; the GLSL lat-long got the same prescale afterwards).\n\n";
    if (gpu) {
        const GpuInfo i = gpuInfo();
        md << "GPU column: GLSL mappings (`shaders/mapping/*.glsl`) through `shaders/test/mapping_probe.frag` on "
           << i.glRenderer << ", OpenGL " << i.glVersion << " (EGL " << i.platform << ").\n\n";
    } else {
        md << "GPU column: not run (no GPU context: " << gpuInfo().reason << ").\n\n";
    }
    md << "## Mappings\n\n"
          "Each stiff input direction is mapped by the `float` and `double` instantiations of the mapping templates "
          "(`libenvmap/include/envmap/mapping/*.h`) and by the GLSL mirror. *Error* is the angle (radians) between "
          "where the result points and where the `long double` instantiation of the same template, on the same input, "
          "points. *Bound* is what the tests allow: 16 ulps of the type times the mapping's conditioning (1, except "
          "the sphere map near -Z: 2 / cos(theta/2)). Zero and non-finite inputs are not directions: every mapping "
          "returns the centre of face 0, exactly, on every device.\n\n";
    for (Format f : kFormats) {
        md << "### " << toString(f) << "\n\n"
           << "| case | result (double) | float error | double error | bound (float / double) | GPU error | what the code does |\n"
           << "|---|---|---|---|---|---|---|\n";
        for (const MappingRow& r : rows) {
            if (r.format != f) continue;
            std::string gpuCell = "-";
            if (r.gpuRun) {
                const bool centre = r.resultGpu.face == 0 && r.resultGpu.u == 0.5f && r.resultGpu.v == 0.5f;
                if (r.degenerate) gpuCell = centre ? "centre" : "NOT the centre";
                else if (denormalCase(r.caseName) && centre) gpuCell = "flushed to 0: centre";
                else gpuCell = sci(r.errGpu) + (r.resultGpu.face != r.resultF.face ? " (other face)" : "");
            }
            const std::string& what = r.what;
            md << "| " << escape(r.caseName) << " | " << uvText(r.resultD.face, r.resultD.u, r.resultD.v, f) << " | "
               << (r.degenerate ? "-" : sci(r.errF)) << " | " << (r.degenerate ? "-" : sci(r.errD)) << " | "
               << (r.degenerate ? "exact" : sci(r.boundF) + " / " + sci(r.boundD)) << " | " << gpuCell << " | "
               << escape(what) << " |\n";
            if (!r.degenerate) {
                EXPECT_LE(r.errF, r.boundF) << r.caseName << " " << toString(f);
                EXPECT_LE(r.errD, r.boundD) << r.caseName << " " << toString(f);
            }
        }
        md << "\n";
    }

    md << "## Values through the filters\n\n"
          "A constant map of value c converted from every format to every format (cube-equivalent 8 -> 6 texels) "
          "with each filter: the largest relative deviation from c over all outputs and source/target pairs, "
          "and whether every output kept c's sign. What the code does: every filter is a normalised convex "
          "combination (bicubic clamps to its central 2x2 texels), so a constant passes unchanged up to float "
          "rounding; negative values are data, never clamped.\n\n"
          "| c | filter | CPU max rel. deviation | GPU max rel. deviation | sign kept (CPU / GPU) |\n|---|---|---|---|---|\n";
    for (float c : {1e30f, 1e-30f, -1.0f, -1e30f, -1e-30f, 1e-40f, 1.7e38f}) {
        for (Filter filter : kFilters) {
            ValueResult cpu, gpuR;
            bool gpuRan = false;
            for (Format from : kFormats)
                for (Format to : kFormats) {
                    const ValueResult r = constantThrough(from, to, filter, c, false);
                    cpu.maxRelDeviation = std::max(cpu.maxRelDeviation, r.maxRelDeviation);
                    cpu.signKept &= r.signKept;
                    cpu.finite &= r.finite;
                    if (gpu && filter != Filter::Area) {
                        const ValueResult g = constantThrough(from, to, filter, c, true);
                        gpuR.maxRelDeviation = std::max(gpuR.maxRelDeviation, g.maxRelDeviation);
                        gpuR.signKept &= g.signKept;
                        gpuR.finite &= g.finite;
                        gpuRan = true;
                    }
                }
            auto dev = [](const ValueResult& r) { return r.finite ? sci(r.maxRelDeviation) : std::string("**not finite**"); };
            std::ostringstream cs;
            cs << c;
            md << "| " << cs.str() << " | " << toString(filter) << " | " << dev(cpu) << " | "
               << (gpuRan ? dev(gpuR) : "-") << " | " << (cpu.signKept ? "yes" : "no") << " / "
               << (gpuRan ? (gpuR.signKept ? "yes" : "no") : "-") << " |\n";
        }
    }
    md << "\nDenormal constants (1e-40) keep only a few significant bits through the weights' products on the CPU; "
          "the GPU flushes denormals to zero (GLSL allows it), so there a 1e-40 map becomes 0. Near the float "
          "maximum (1.7e38) the cube sampler's corner border texel was (a + b + c) / 3 in float and overflowed "
          "(+Inf within a texel of a cube corner); it is now summed in double "
          "(fixed in f75e55b; `NearOverflowConstantCubeStaysFiniteAtCorners`).\n\n";

    md << "## Non-finite texels\n\n"
          "One NaN or +Inf texel in a 16x16-face cube (inside a face, or at a face corner where the sampler's "
          "border tables mix three faces), converted to every format at cube-equivalent 24 with each filter. "
          "`--nan repair` (default) reads it as 0 in every filter tap: the output is bit for bit that of the source "
          "with a 0 there, and the CLI reports the count. `--nan keep` lets it reach the output texels whose "
          "footprint touches it: the table gives how many, and the largest angle from the bad texel to one "
          "of them (a spread beyond the footprint would be a bug). `--nan error` refuses with Error(Numeric) "
          "naming the count. The GPU bicubic used to drop a kept NaN in its anti-ringing clamp (GLSL min/max may "
          "return the non-NaN operand); fixed in f75e55b, `GpuBicubicKeepsNonFiniteValuesLikeTheCpu`.\n\n"
          "| bad texel | target | filter | keep: non-finite outputs CPU / GPU | keep: max angle (rad) | bound (rad) | repair: non-finite |\n"
          "|---|---|---|---|---|---|---|\n";
    for (float bad : {std::numeric_limits<float>::quiet_NaN(), INFINITY})
        for (bool corner : {false, true})
            for (Format to : kFormats)
                for (Filter filter : kFilters) {
                    const NanRun keep = nanRun(bad, corner, to, filter, NanPolicy::Keep, false);
                    const NanRun rep = nanRun(bad, corner, to, filter, NanPolicy::Repair, false);
                    std::string g = "-";
                    if (gpu && filter != Filter::Area)
                        g = std::to_string(nanRun(bad, corner, to, filter, NanPolicy::Keep, true).nonFinite);
                    EXPECT_LE(keep.maxAngle, spreadBound(filter, to));
                    md << "| " << (std::isnan(bad) ? "NaN" : "+Inf") << (corner ? " at a corner" : " inside") << " | "
                       << toString(to) << " | " << toString(filter) << " | " << keep.nonFinite << " / " << g << " | "
                       << std::setprecision(3) << keep.maxAngle << " | " << spreadBound(filter, to) << " | "
                       << rep.nonFinite << " |\n";
                }

    md << "\n## Sizes\n\n"
          "| case | result | what the code does |\n|---|---|---|\n";
    auto refusal = [](const std::function<void()>& f) {
        try {
            f();
            return std::string("accepted");
        } catch (const Error& e) {
            return "Error(Usage): " + std::string(e.what());
        } catch (const std::exception& e) {
            return "**" + std::string(e.what()) + "**";
        }
    };
    md << "| 1x1 faces, 2x1 lat-long, both grids, every filter | every stiff direction answered within the source's "
          "range (tested) | node grids with one texel use its centre; footprints clamp to the face |\n";
    for (Format f : kFormats)
        for (int size : {1 << 30, INT_MAX}) {
            ConvertOptions o;
            o.to = f;
            o.size = size;
            md << "| convert to " << toString(f) << " --size " << size << " | "
               << escape(refusal([&] { (void)convert(EnvMap(Format::Cube, 1, 1), o); }))
               << " | checked in faceDims/checkImageSize before allocation (int64 arithmetic) |\n";
        }
    md << "| Image 65536 x 65536 x 4 | " << escape(refusal([] { checkImageSize(65536, 65536, 4); }))
       << " | 2^32 pixels is within kMaxPixels (2^34): allowed; file headers are further limited to half the "
          "machine's memory |\n";
    md << "| Image INT_MAX x INT_MAX | " << escape(refusal([] { Image i(INT_MAX, INT_MAX, 4); })) << " | refused |\n";

    md << "\n## Energy\n\n"
          "A lat-long 2048 with a 2-degree sun of peak 1e6 over a background of ~1, reduced with the area filter; "
          "energy = sum of texel value x exact texel solid angle (long double). The filter accumulates in double "
          "and normalises by the summed weights.\n\n"
          "| target | cube-equivalent size | energy / source energy - 1 |\n|---|---|---|\n";
    {
        AnalyticEnv env;
        env.lobePeak = 1e6;
        env.lobeWidthDeg = 2;
        env.lobeDir = kSunFront;
        const EnvMap src = makeAnalytic(Format::LatLong, 2048, env, 1);
        const LD e0 = energyOf(src);
        ConvertOptions o;
        o.filter = Filter::Area;
        for (Format to : kFormats)
            for (int cubeSize : {4, 128}) {
                o.to = to;
                o.size = defaultSize(Format::Cube, cubeSize, to);
                md << "| " << toString(to) << " | " << cubeSize << " | " << sci(energyOf(convert(src, o)) / e0 - 1)
                   << " |\n";
            }
    }

    std::ofstream out(path);
    out << md.str();
    ASSERT_TRUE(out.good()) << "cannot write " << path;
    std::cout << "[ stability ] wrote " << path << "\n";
}

}  // namespace envmap
