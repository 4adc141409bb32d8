// Stiff and extreme cases, continuity: converted maps are continuous across every cube edge,
// the lat-long seam, the poles and the rims.
#include "support/stability_cases.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace envmap {

using namespace stability;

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

}  // namespace envmap
