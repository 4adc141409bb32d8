// The stiff and extreme cases of the stability tests (tests/unit/test_stability_*.cpp) and of
// their report, docs/stability.md (`envmap-bench stability-report`): the mappings on singular
// points, seams, ties, denormal, huge, zero and non-finite inputs in float, double (and GLSL
// through the mapping probe), with errors against a long-double evaluation of the same
// templates; extreme and non-finite texel values through every filter; energy totals. The
// tests assert on these cases; the report tabulates the same cases and bounds.
#pragma once

#include "support/analytic_env.h"

#include <envmap/formats.h>
#include <envmap/analyze.h>
#include <envmap/convert.h>
#include <envmap/error.h>
#include <envmap/gpu.h>
#include <envmap/image.h>
#include <envmap/mapping/cube.h>
#include <envmap/mapping/latlong.h>
#include <envmap/mapping/paraboloid.h>
#include <envmap/mapping/solid_angle.h>
#include <envmap/mapping/sphere.h>
#include <envmap/sampler.h>

#ifdef ENVMAP_HAS_GL
#include "support/gpu_probe.h"
#endif

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace envmap::stability {

using LD = long double;
inline constexpr auto kFormats = kAllFormats;  // every format of the registry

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

inline std::vector<StiffCase> stiffCases() {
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
    return visit(f, [&](auto m) { return decltype(m)::toFace(d); });
}

template <class T> Vec3<T> toDirectionT(Format f, int face, T u, T v) {
    return visit(f, [&](auto m) { return decltype(m)::toDirection(face, u, v); });
}

inline LD angle(const Vec3<LD>& a, const Vec3<LD>& b) {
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
    // The equal-area map's inverse chains a square root, two atan2 and a product; on the GPU,
    // whose atan the GLSL specification leaves to the implementation, the direction
    // (-1, 0, -1) came out 8.6e-6 (18 eps) from the exact (u, v) on llvmpipe.
    if (f == Format::OctahedralEqualArea) k = 2;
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

inline bool inRange(Format f, int face, double u, double v) {
    return face >= 0 && face < faceCount(f) && std::isfinite(u) && std::isfinite(v) && u >= 0 && u <= 1 && v >= 0 &&
           v <= 1;
}

#ifdef ENVMAP_HAS_GL
// The mapping probe (tests/support/gpu_probe.h), MODE 0: toFace.
inline std::vector<float> gpuToFace(Format f, const std::vector<Vec3f>& dirs) {
    std::vector<float> input(dirs.size() * 4, 1.0f);
    for (std::size_t i = 0; i < dirs.size(); ++i)
        for (int k = 0; k < 3; ++k) input[i * 4 + std::size_t(k)] = dirs[i][k];
    return test::runMappingProbe(f, 0, input, int(dirs.size()), 1);
}
#endif

inline std::vector<MappingRow> evaluateMappings(bool withGpu) {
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
inline bool denormalCase(const std::string& name) { return name.find("denorm") != std::string::npos; }

inline EnvMap constantMap(Format f, int size, float value, int channels = 1, Grid g = Grid::Cell) {
    EnvMap m(f, size, channels, g);
    std::fill(m.storage().pixels().begin(), m.storage().pixels().end(), value);
    return m;
}

struct ValueResult {
    double maxRelDeviation = 0;  // over all outputs, |out - c| / |c|
    bool signKept = true, finite = true;
};

inline ValueResult constantThrough(Format from, Format to, Filter filter, float c, bool gpu) {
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

inline constexpr Filter kFilters[] = {Filter::Nearest, Filter::Bilinear, Filter::Bicubic, Filter::Area};

// One bad texel in a cube source, at a face corner (where the border tables mix three faces)
// or inside a face; converted with `filter` and `policy`.
struct NanRun {
    EnvMap out;
    std::int64_t nonFinite = 0;
    double maxAngle = 0;  // largest angle from the bad texel to a non-finite output texel
};

inline EnvMap badSource(float bad, bool corner, float fill = -1) {
    const AnalyticEnv env;
    EnvMap m = makeAnalytic(Format::Cube, 16, env, 1);
    if (fill >= 0) std::fill(m.storage().pixels().begin(), m.storage().pixels().end(), fill);
    m.face(cube::PosZ).at(corner ? 0 : 9, corner ? 0 : 6)[0] = bad;
    return m;
}

inline Vec3d badDirection(bool corner) {
    return cube::toDirection(cube::PosZ, corner ? 0.5 / 16 : 9.5 / 16, corner ? 0.5 / 16 : 6.5 / 16);
}

inline NanRun nanRun(float bad, bool corner, Format to, Filter filter, NanPolicy policy, bool gpu) {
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
inline double spreadBound(Filter f, Format to) {
    const double srcTexel = 2.0 / 16, outTexel = 2.0 * kPi<double> / (4 * defaultSize(Format::Cube, 24, Format::Cube));
    const double taps = f == Filter::Nearest ? 1 : f == Filter::Bilinear ? 1.5 : 2.5;
    return (taps + 1) * srcTexel + (f == Filter::Area ? 2 * outTexel : 0) + (to == Format::Sphere ? 0.05 : 0);
}

// Inside +Z: away from cube edges, the sphere map's rim and the paraboloid seam, where the area
// filter's midpoint rule (not its accumulation) limits the accuracy at tiny output sizes.
inline const Vec3d kSunFront = glm::normalize(Vec3d(0.2, 0.3, 0.93));

// A lat-long 2048 with a 2-degree sun of peak 1e6 at kSunFront over a background of ~1: the
// energy case of the tests and the report.
inline EnvMap millionToOneSun() {
    AnalyticEnv env;
    env.lobePeak = 1e6;
    env.lobeWidthDeg = 2;
    env.lobeDir = kSunFront;
    return makeAnalytic(Format::LatLong, 2048, env, 1);
}

// Integral of channel 0: exact texel solid angles, long-double sum.
inline LD energyOf(const EnvMap& m) {
    LD e = 0;
    for (int f = 0; f < m.faceCount(); ++f)
        for (int y = 0; y < m.faceHeight(); ++y)
            for (int x = 0; x < m.faceWidth(); ++x)
                e += LD(texelSolidAngle(m.format(), m.grid(), m.size(), f, x, y)) * m.face(f).at(x, y)[0];
    return e;
}

}  // namespace envmap::stability
