// The area filter (solid-angle-weighted footprint integral) and bicubic interpolation:
// white furnace, energy preservation over the sphere, faces and hemispheres, aliasing of a
// fine checker against bilinear, and enlargement without blur.
#include "support/analytic_env.h"

#include <envmap/formats.h>

#include <envmap/convert.h>
#include <envmap/mapping/cube.h>
#include <envmap/mapping/latlong.h>
#include <envmap/sampler.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace envmap;
using envmap::test::AnalyticEnv;
using envmap::test::makeAnalytic;

namespace {

constexpr auto kFormats = kAllFormats;  // every format of the registry

// Solid angle of texel (x, y) by a 12 x 12 midpoint rule on dOmega/(du dv): relative error
// ~1e-7 at these sizes, far below the 1e-4 being tested.
double texelSolidAngle(const EnvMap& m, int x, int y) {
    const Vec2d bu = gridTexelBounds<double>(m.grid(), x, m.faceWidth());
    const Vec2d bv = gridTexelBounds<double>(m.grid(), y, m.faceHeight());
    const int k = 12;
    double s = 0;
    for (int j = 0; j < k; ++j)
        for (int i = 0; i < k; ++i)
            s += solidAngleDensity(m.format(), bu.x + (i + 0.5) / k * (bu.y - bu.x),
                                           bv.x + (j + 0.5) / k * (bv.y - bv.x));
    return s * (bu.y - bu.x) * (bv.y - bv.x) / (k * k);
}

// Integral of channel 0 over the texels whose centre direction satisfies `keep`.
template <class Keep> double energy(const EnvMap& m, Keep keep) {
    double e = 0;
    for (int f = 0; f < m.faceCount(); ++f)
        for (int y = 0; y < m.faceHeight(); ++y)
            for (int x = 0; x < m.faceWidth(); ++x) {
                const Vec3d d = faceToDirection(m.format(), f, gridCentre<double>(m.grid(), x, m.faceWidth()),
                                                gridCentre<double>(m.grid(), y, m.faceHeight()));
                if (!keep(f, d)) continue;
                e += texelSolidAngle(m, x, y) * m.face(f).at(x, y)[0];
            }
    return e;
}

double totalEnergy(const EnvMap& m) {
    return energy(m, [](int, const Vec3d&) { return true; });
}

}  // namespace

TEST(AreaFilter, WhiteFurnaceStaysConstantEverywhere) {
    for (Format from : kFormats) {
        EnvMap src(from, defaultSize(Format::Cube, 64, from), 3);
        for (float& v : src.storage().pixels()) v = 3.7f;
        for (Format to : kFormats)
            for (Grid g : {Grid::Cell, Grid::Node}) {
                ConvertOptions o;
                o.to = to;
                o.size = defaultSize(Format::Cube, 24, to);
                o.filter = Filter::Area;
                o.grid = g;
                const EnvMap out = convert(src, o);
                for (float v : out.storage().pixels())
                    ASSERT_NEAR(v, 3.7f, 3.7f * 2e-7f) << toString(from) << " -> " << toString(to);
            }
    }
}

// Energy over the whole sphere is preserved by the area filter to 1e-4 relative, for a map
// with a small bright lobe (peak 1e3, radius 4 degrees: half the energy), from every format
// to every format, reducing by about 4x.
TEST(AreaFilter, PreservesEnergyOverTheSphere) {
    AnalyticEnv env;
    env.lobePeak = 1000;
    env.lobeWidthDeg = 4;
    for (Format from : kFormats) {
        const EnvMap src = makeAnalytic(from, defaultSize(Format::Cube, 128, from), env);
        const double e0 = totalEnergy(src);
        for (Format to : kFormats) {
            ConvertOptions o;
            o.to = to;
            o.size = defaultSize(Format::Cube, 32, to);
            o.filter = Filter::Area;
            const double e1 = totalEnergy(convert(src, o));
            EXPECT_NEAR(e1 / e0, 1.0, 1e-4) << toString(from) << " -> " << toString(to);
            // Point sampling the same reduction misses or doubles the lobe's share.
            o.filter = Filter::Bilinear;
            const double eb = totalEnergy(convert(src, o));
            RecordProperty(std::string(toString(from)) + "_" + std::string(toString(to)) + "_bilinear_energy_error",
                           std::to_string(eb / e0 - 1.0));
        }
    }
}

// Over a single face of a cube and over the +Z hemisphere, the area filter's integral
// matches the analytic integral of the environment (the source is a fine lat-long).
TEST(AreaFilter, PreservesEnergyOverFacesAndHemispheres) {
    AnalyticEnv env;
    env.lobePeak = 1000;
    env.lobeWidthDeg = 4;
    env.lobeDir = glm::normalize(Vec3d(0.2, 0.1, 0.97));  // inside +Z, away from face edges
    const EnvMap src = makeAnalytic(Format::LatLong, 2048, env);
    ConvertOptions o;
    o.to = Format::Cube;
    o.size = 32;
    o.filter = Filter::Area;
    const EnvMap cube = convert(src, o);
    // Analytic integrals by a fine quadrature on a 512^2 cube face (exact Jacobian weights).
    auto faceIntegral = [&](int face) {
        const int n = 512;
        double s = 0;
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const double u = (x + 0.5) / n, v = (y + 0.5) / n;
                s += solidAngleDensity(Format::Cube, u, v) * env(cube::toDirection(face, u, v), 0);
            }
        return s / (double(n) * n);
    };
    for (int face = 0; face < 6; ++face) {
        const double e = energy(cube, [face](int f, const Vec3d&) { return f == face; });
        EXPECT_NEAR(e / faceIntegral(face), 1.0, 1e-4) << "face " << face;
    }
    // Hemisphere z > 0 from the paraboloid's front half, whose domain is exactly it.
    o.to = Format::Paraboloid;
    o.size = 64;
    const EnvMap par = convert(src, o);
    // Every front texel; the rim's partial texels count with their inside part only.
    const double front = energy(par, [](int f, const Vec3d&) { return f == 0; });
    // Analytic: smooth part 2 pi (1.2 + 0.1) - 0.2 pi over z > 0 (the -0.2 z term), plus the lobe
    // (wholly inside z > 0): pi P w^2 (1 - exp(-4 / w^2)).
    const double w = env.lobeWidthDeg * kPi<double> / 180;
    const double truth = 2 * kPi<double> * 1.3 - 0.2 * kPi<double> +
                         kPi<double> * env.lobePeak * w * w * (1 - std::exp(-4 / (w * w)));
    EXPECT_NEAR(front / truth, 1.0, 1e-4);
}

// A checker of single texels in a 2048-wide lat-long reduced to 32^2 cube faces: the area
// filter returns its mean; bilinear point samples alias into a pattern of 0s and 1s.
TEST(AreaFilter, FineCheckerDoesNotAliasButBilinearDoes) {
    EnvMap src(Format::LatLong, 2048, 1);
    for (int y = 0; y < 1024; ++y)
        for (int x = 0; x < 2048; ++x) src.face(0).at(x, y)[0] = float((x + y) % 2);
    ConvertOptions o;
    o.to = Format::Cube;
    o.size = 32;
    auto worstDeviation = [&](Filter f) {
        o.filter = f;
        const EnvMap out = convert(src, o);
        double worst = 0;
        for (float v : out.storage().pixels()) worst = std::max(worst, std::abs(v - 0.5));
        return worst;
    };
    const double area = worstDeviation(Filter::Area), bilinear = worstDeviation(Filter::Bilinear);
    RecordProperty("area_worst_deviation", std::to_string(area));
    RecordProperty("bilinear_worst_deviation", std::to_string(bilinear));
    // A box over R ~ 20 source texels per side: an unpaired row or column of the checker at
    // the footprint's edge moves the mean by up to 1/(2R) = 0.025.
    EXPECT_LT(area, 0.03);
    EXPECT_GT(bilinear, 0.3);
}

// Enlarging: bicubic beats bilinear on a smooth environment, and the area filter adds no
// blur (it stays within a few percent of bilinear's error).
TEST(AreaFilter, EnlargingWithBicubicAndArea) {
    const AnalyticEnv env;
    const EnvMap src = makeAnalytic(Format::Cube, 16, env);
    ConvertOptions o;
    o.to = Format::LatLong;
    o.size = 512;
    auto rms = [&](Filter f) {
        o.filter = f;
        const EnvMap out = convert(src, o);
        double s = 0;
        long n = 0;
        for (int y = 0; y < out.faceHeight(); ++y)
            for (int x = 0; x < out.faceWidth(); ++x) {
                const Vec3d d = latlong::toDirection((x + 0.5) / out.faceWidth(), (y + 0.5) / out.faceHeight());
                const double e = out.face(0).at(x, y)[0] - env(d, 0);
                s += e * e;
                ++n;
            }
        return std::sqrt(s / n);
    };
    const double bilinear = rms(Filter::Bilinear), bicubic = rms(Filter::Bicubic), area = rms(Filter::Area);
    RecordProperty("rms_bilinear", std::to_string(bilinear));
    RecordProperty("rms_bicubic", std::to_string(bicubic));
    RecordProperty("rms_area", std::to_string(area));
    EXPECT_LT(bicubic, 0.5 * bilinear);
    EXPECT_LT(area, 1.1 * bilinear);
}

// Bicubic never rings past the central texels: a 1e4 spike next to zeros stays within [0, 1e4].
TEST(AreaFilter, BicubicDoesNotRingOnHdrEdges) {
    EnvMap src(Format::LatLong, 64, 1);
    src.face(0).at(20, 10)[0] = 1e4f;
    const EnvSampler s(src, Filter::Bicubic);
    float v;
    for (double u = 0.25; u < 0.40; u += 0.001)
        for (double w = 0.25; w < 0.42; w += 0.003) {
            s.sampleFace(0, u, w, &v);
            ASSERT_GE(v, 0.0f);
            ASSERT_LE(v, 1e4f);
        }
}
