// The area filter's conservative remapping for reductions (convert/area.cpp): constants and
// energy (a small bright sun), texel averages against exact integrals, the lat-long poles and
// cube corners, rotations, disk outputs, the NaN policy, thread counts, and the switch from
// the footprint integral.
#include "support/analytic_env.h"

#include "convert/kernels.h"

#include <envmap/convert.h>
#include <envmap/formats.h>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

using namespace envmap;
using envmap::test::AnalyticEnv;
using envmap::test::makeAnalytic;

namespace {

constexpr auto kFormats = kAllFormats;  // every format of the registry

// Integral of channel c over the map, with the exact texel solid angles.
double exactEnergy(const EnvMap& m, int c = 0) {
    return visit(m.format(), [&](auto f) {
        using M = decltype(f);
        double e = 0;
        for (int y = 0; y < m.faceHeight(); ++y) {
            double rowOmega = M::rowsAlike ? M::texelSolidAngle(m.grid(), m.size(), 0, y) : 0;
            for (int x = 0; x < m.faceWidth(); ++x) {
                const double omega = M::rowsAlike ? rowOmega : M::texelSolidAngle(m.grid(), m.size(), x, y);
                for (int face = 0; face < m.faceCount(); ++face) e += omega * double(m.face(face).at(x, y)[c]);
            }
        }
        return e;
    });
}

// The true average of `env` (channel c) over output texel (face, x, y) of `m`, rotated by
// `rotation` (the value at d is env(R^T d)): an n x n midpoint rule on dOmega/(du dv).
template <class Env>
double trueAverage(const EnvMap& m, int face, int x, int y, const Env& env, int c, int n, const Mat3d& toSource = Mat3d(1.0)) {
    const Vec2d bu = gridTexelBounds<double>(m.grid(), x, m.faceWidth());
    const Vec2d bv = gridTexelBounds<double>(m.grid(), y, m.faceHeight());
    double s = 0, w = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const double u = bu.x + (i + 0.5) / n * (bu.y - bu.x), v = bv.x + (j + 0.5) / n * (bv.y - bv.x);
            const double wt = solidAngleDensity(m.format(), u, v);
            if (wt <= 0) continue;
            s += wt * env(toSource * faceToDirection(m.format(), face, u, v), c);
            w += wt;
        }
    return w > 0 ? s / w : 0;
}


}  // namespace

// A constant stays constant to rounding through the remapping, from every format to every
// format, either grid, rotated or not.
TEST(AreaRemap, ConstantStaysConstant) {
    for (Format from : kFormats) {
        EnvMap src(from, defaultSize(Format::Cube, 128, from), 3);
        for (float& v : src.storage().pixels()) v = 3.7f;
        for (Format to : kFormats)
            for (Grid g : {Grid::Cell, Grid::Node})
                for (bool rotate : {false, true}) {
                    ConvertOptions o;
                    o.to = to;
                    o.size = defaultSize(Format::Cube, 16, to);
                    o.filter = Filter::Area;
                    o.grid = g;
                    if (rotate) o.rotation = rotationFromYawPitchRoll(31, -17, 5);
                    const EnvMap out = convert(src, o);
                    for (float v : out.storage().pixels())
                        ASSERT_NEAR(v, 3.7f, 3.7f * 2e-7f) << toString(from) << " -> " << toString(to);
                }
    }
}

// The same bits for any thread count (the sums are kept per fixed chunk of source rows).
TEST(AreaRemap, OutputIsBitIdenticalForAnyThreadCount) {
    AnalyticEnv env;
    env.lobePeak = 500;
    const EnvMap src = makeAnalytic(Format::LatLong, 1024, env);
    for (Format to : kFormats) {
        ConvertOptions o;
        o.to = to;
        o.size = defaultSize(Format::Cube, 16, to);
        o.filter = Filter::Area;
        o.threads = 1;
        const EnvMap ref = convert(src, o);
        for (int t : {2, 3, 7}) {
            o.threads = t;
            const EnvMap out = convert(src, o);
            EXPECT_EQ(0, std::memcmp(ref.storage().data(), out.storage().data(), ref.storage().pixels().size() * sizeof(float)))
                << toString(to) << " threads " << t;
        }
    }
}

// A small bright sun (a disc of radius 0.35 degrees, 2.4 source texels, at 1e5 over a
// background of 0.5) keeps its energy through large reductions to every format.
TEST(AreaRemap, SunEnergyIsPreserved) {
    const Vec3d sun = glm::normalize(Vec3d(0.3, 0.55, -0.78));
    const double radius = 0.35 * kPi<double> / 180;
    EnvMap src(Format::LatLong, 2048, 1);
    for (int y = 0; y < src.faceHeight(); ++y)
        for (int x = 0; x < src.faceWidth(); ++x) {
            const Vec3d d = faceToDirection(Format::LatLong, 0, (x + 0.5) / 2048, (y + 0.5) / 1024);
            src.face(0).at(x, y)[0] = std::acos(std::clamp(glm::dot(d, sun), -1.0, 1.0)) < radius ? 1e5f : 0.5f;
        }
    const double e0 = exactEnergy(src);
    for (Format to : kFormats) {
        ConvertOptions o;
        o.to = to;
        o.size = defaultSize(Format::Cube, 16, to);
        o.filter = Filter::Area;
        const double e1 = exactEnergy(convert(src, o)), eg = exactEnergy(detail::convertArea(src, o, false));
        RecordProperty(std::string(toString(to)) + "_energy_error", std::to_string(e1 / e0 - 1));
        RecordProperty(std::string(toString(to)) + "_footprint_integral_energy_error", std::to_string(eg / e0 - 1));
        std::printf("sun %s: remap %.3g footprint %.3g\n", std::string(toString(to)).c_str(), e1 / e0 - 1, eg / e0 - 1);
        // The sphere map's back hemisphere (the sun is there) is too compressed near its rim
        // for the remapping: those texels keep the footprint integral (9e-3 alone).
        EXPECT_NEAR(e1 / e0, 1.0, to == Format::Sphere ? 1e-4 : 1e-5) << toString(to);
    }
}

namespace {

// Whether all four corners of texel (x, y) lie inside the domain (every texel of a non-disk
// format), or none does and neither does its centre.
bool corners(const EnvMap& m, int x, int y, bool inside) {
    const Vec2d bu = gridTexelBounds<double>(m.grid(), x, m.faceWidth());
    const Vec2d bv = gridTexelBounds<double>(m.grid(), y, m.faceHeight());
    const Vec2d c(gridCentre<double>(m.grid(), x, m.faceWidth()), gridCentre<double>(m.grid(), y, m.faceHeight()));
    for (const Vec2d p : {Vec2d(bu.x, bv.x), Vec2d(bu.y, bv.x), Vec2d(bu.x, bv.y), Vec2d(bu.y, bv.y), c})
        if (uvInDomain(m.format(), p.x, p.y) != inside) return false;
    return true;
}

struct AverageErrors {
    double maxRel = 0, rms = 0;
};

// Relative errors of channel 0 of `out` against the true texel averages of `env`.
template <class Env> AverageErrors averageErrors(const EnvMap& out, const Env& env, int n, const Mat3d& toSource = Mat3d(1.0)) {
    AverageErrors e;
    double s = 0;
    long count = 0;
    for (int face = 0; face < out.faceCount(); ++face)
        for (int y = 0; y < out.faceHeight(); ++y)
            for (int x = 0; x < out.faceWidth(); ++x) {
                if (!corners(out, x, y, true)) continue;  // rim texels: the truth's quadrature is too coarse there
                const double t = trueAverage(out, face, x, y, env, 0, n, toSource);
                const double rel = std::abs(out.face(face).at(x, y)[0] - t) / t;
                e.maxRel = std::max(e.maxRel, rel);
                s += rel * rel;
                ++count;
            }
    e.rms = std::sqrt(s / double(count));
    return e;
}

}  // namespace

// Texel averages of a smooth environment through a 16:1 reduction (three levels) match the
// exact integrals over each output texel, as closely as the footprint integral alone does.
TEST(AreaRemap, TexelAveragesMatchExactIntegrals) {
    const AnalyticEnv env;
    const EnvMap src = makeAnalytic(Format::LatLong, 2048, env);
    for (Format to : kFormats) {
        SCOPED_TRACE(std::string(toString(to)));
        ConvertOptions o;
        o.to = to;
        o.size = defaultSize(Format::Cube, 32, to);
        o.filter = Filter::Area;
        const AverageErrors remap = averageErrors(convert(src, o), env, 24);
        const AverageErrors gather = averageErrors(detail::convertArea(src, o, false), env, 24);
        RecordProperty(std::string(toString(to)) + "_remap_max_rel", std::to_string(remap.maxRel));
        RecordProperty(std::string(toString(to)) + "_gather_max_rel", std::to_string(gather.maxRel));
        std::printf("averages %s: remap max %.3g rms %.3g; footprint max %.3g rms %.3g\n", std::string(toString(to)).c_str(),
                    remap.maxRel, remap.rms, gather.maxRel, gather.rms);
        EXPECT_LT(remap.maxRel, 1e-4);
        EXPECT_LT(remap.rms, 2e-5);
    }
}

// The lat-long poles (no row of zeros or spikes where every texel is the pole) and the cube
// corners (three faces meet) get their true averages through large reductions, as closely as
// the footprint integral alone gets them (near a lat-long output's poles its texels are too
// narrow along the parallels for the remapping: they keep the footprint integral).
TEST(AreaRemap, PolesAndCubeCorners) {
    AnalyticEnv env;
    env.lobePeak = 50;
    env.lobeWidthDeg = 6;
    env.lobeDir = glm::normalize(Vec3d(0.1, 0.98, 0.1));  // near the north pole
    auto worst = [&](const EnvMap& out, const std::vector<std::array<int, 3>>& texels) {
        double w = 0;
        for (const auto& [face, x, y] : texels) {
            const double v = out.face(face).at(x, y)[0];
            EXPECT_GT(v, 0.1) << "face " << face << " texel " << x << "," << y;
            const double e = std::abs(v / trueAverage(out, face, x, y, env, 0, 32) - 1);
            w = std::max(w, e);
        }
        return w;
    };
    {
        const EnvMap src = makeAnalytic(Format::Cube, 512, env);
        ConvertOptions o;
        o.to = Format::LatLong;
        o.size = 64;
        o.filter = Filter::Area;
        std::vector<std::array<int, 3>> poles;
        for (int y : {0, 1, 30, 31})
            for (int x = 0; x < 64; ++x) poles.push_back({0, x, y});
        const double remap = worst(convert(src, o), poles), footprint = worst(detail::convertArea(src, o, false), poles);
        std::printf("lat-long pole rows: remap %.3g footprint %.3g\n", remap, footprint);
        EXPECT_LT(remap, 1e-3);
        EXPECT_LE(remap, 1.05 * footprint + 1e-5);
    }
    {
        const EnvMap src = makeAnalytic(Format::LatLong, 2048, env);
        ConvertOptions o;
        o.to = Format::Cube;
        o.size = 16;
        o.filter = Filter::Area;
        std::vector<std::array<int, 3>> corners;
        for (int face = 0; face < 6; ++face)
            for (int y : {0, 15})
                for (int x : {0, 15}) corners.push_back({face, x, y});
        const double remap = worst(convert(src, o), corners), footprint = worst(detail::convertArea(src, o, false), corners);
        std::printf("cube corners: remap %.3g footprint %.3g\n", remap, footprint);
        EXPECT_LT(remap, 2e-4);
    }
}

// Rotations, disk outputs with either outside policy, and the NaN policy on the reduced path.
TEST(AreaRemap, RotationsDisksAndNanPolicy) {
    const AnalyticEnv env;
    const EnvMap src = makeAnalytic(Format::LatLong, 2048, env);
    ConvertOptions o;
    o.filter = Filter::Area;
    o.rotation = rotationFromYawPitchRoll(31, -17, 5);
    const Mat3d toSource = glm::transpose(o.rotation);
    for (Format to : {Format::Cube, Format::Sphere, Format::Paraboloid})
        for (Outside outside : {Outside::Zero, Outside::Extend}) {
            SCOPED_TRACE(std::string(toString(to)) + (outside == Outside::Zero ? " zero" : " extend"));
            o.to = to;
            o.size = defaultSize(Format::Cube, 16, to);
            o.outside = outside;
            const EnvMap out = convert(src, o);
            EXPECT_LT(averageErrors(out, env, 24, toSource).maxRel, 2e-4);
            for (int face = 0; face < out.faceCount(); ++face)
                for (int y = 0; y < out.faceHeight(); ++y)
                    for (int x = 0; x < out.faceWidth(); ++x) {
                        const float v = out.face(face).at(x, y)[0];
                        if (!corners(out, x, y, false)) continue;
                        // Wholly outside: 0, or the continuation's value (positive here).
                        if (outside == Outside::Zero) ASSERT_EQ(v, 0.0f);
                        else ASSERT_GT(v, 0.1f);
                    }
        }
    // Repair reads non-finite texels as 0: the same result as a source with zeros there.
    EnvMap bad = src, zeroed = src;
    for (int i : {1000, 500000, 1500000}) {
        bad.storage().pixels()[std::size_t(i) * 3] = std::numeric_limits<float>::quiet_NaN();
        bad.storage().pixels()[std::size_t(i) * 3 + 1] = std::numeric_limits<float>::infinity();
        zeroed.storage().pixels()[std::size_t(i) * 3] = 0;
        zeroed.storage().pixels()[std::size_t(i) * 3 + 1] = 0;
    }
    ConvertOptions r;
    r.to = Format::Cube;
    r.size = 16;
    r.filter = Filter::Area;
    r.nan = NanPolicy::Repair;
    const EnvMap a = convert(bad, r), b = convert(zeroed, r);
    for (std::size_t i = 0; i < a.storage().pixels().size(); ++i) ASSERT_EQ(a.storage().pixels()[i], b.storage().pixels()[i]);
    r.nan = NanPolicy::Keep;
    std::int64_t nans = 0;
    const EnvMap kept = convert(bad, r);
    for (float v : kept.storage().pixels()) nans += std::isnan(v);
    EXPECT_GT(nans, 0);
}

// Just past the switch (source texels 1/4.25 of the output's, where most texels take the
// remapping) the two methods agree: on a smooth environment to well below either one's
// error against the truth, and on a sharp lobe within a small part of its peak.
TEST(AreaRemap, SwitchIsContinuous) {
    for (double peak : {0.0, 1000.0}) {
        AnalyticEnv env;
        env.lobePeak = peak;
        env.lobeWidthDeg = 4;
        for (Format from : kFormats) {
            SCOPED_TRACE(std::string(toString(from)) + (peak > 0 ? " with a lobe" : " smooth"));
            const EnvMap src = makeAnalytic(from, defaultSize(Format::Cube, 136, from), env);
            ConvertOptions o;
            o.to = Format::Cube;
            o.size = 32;
            o.filter = Filter::Area;
            const EnvMap one = convert(src, o), none = detail::convertArea(src, o, false);
            double worst = 0, worstVsPeak = 0;
            for (std::size_t i = 0; i < one.storage().pixels().size(); ++i) {
                const double a = one.storage().pixels()[i], b = none.storage().pixels()[i];
                worst = std::max(worst, std::abs(a - b) / std::abs(b));
                worstVsPeak = std::max(worstVsPeak, std::abs(a - b) / (2.2 + peak));
            }
            std::printf("switch %s %s: max rel %.3g, vs peak %.3g, energy %.3g\n", std::string(toString(from)).c_str(),
                        peak > 0 ? "lobe" : "smooth", worst, worstVsPeak, exactEnergy(one) / exactEnergy(none) - 1);
            // Measured: at most 3.1e-4 relative (smooth), 1.2e-4 of the peak (lobe).
            if (peak == 0) EXPECT_LT(worst, 1e-3);
            else EXPECT_LT(worstVsPeak, 5e-4);
            EXPECT_NEAR(exactEnergy(one) / exactEnergy(none), 1.0, 1e-4);
        }
    }
}
