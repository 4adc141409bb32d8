// The scoring of envmap-bench accuracy (bench_score.h).
#include "bench_score.h"

#include <envmap/analyze.h>
#include <envmap/formats.h>
#include <envmap/parallel.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace envmap::bench {

// Texel averages of the analytic environment: k x k midpoint rule weighted by each
// sub-sample's solid angle (dOmega ~ density), k large enough to resolve the sun.
EnvMap averagedTruth(Format f, int size, Grid g, const AnalyticEnv& env, int k) {
    EnvMap m(f, size, 3, g);
    const int fw = m.faceWidth(), fh = m.faceHeight();
    parallelFor(std::int64_t(fh) * m.faceCount(), 0, [&](std::int64_t b, std::int64_t e, int) {
        for (std::int64_t r = b; r < e; ++r) {
            const int face = int(r / fh), y = int(r % fh);
            const Vec2d bv = gridTexelBounds<double>(g, y, fh);
            for (int x = 0; x < fw; ++x) {
                const Vec2d bu = gridTexelBounds<double>(g, x, fw);
                double acc[3] = {0, 0, 0}, wsum = 0;
                for (int j = 0; j < k; ++j)
                    for (int i = 0; i < k; ++i) {
                        const double u = bu.x + (i + 0.5) / k * (bu.y - bu.x);
                        const double v = bv.x + (j + 0.5) / k * (bv.y - bv.x);
                        if (!uvInDomain(f, u, v)) continue;
                        // Solid-angle weight of the sub-sample: the texel's measure is uniform
                        // enough inside one texel that the direction's density suffices.
                        const Vec3d d = faceToDirection(f, face, u, v);
                        const double w = solidAngleDensity(f, u, v);
                        const double lobe = env.lobe(d);  // shared by the channels
                        for (int c = 0; c < 3; ++c) acc[c] += w * (AnalyticEnv::smooth(d, c) + lobe);
                        wsum += w;
                    }
                float* p = m.face(face).at(x, y);
                for (int c = 0; c < 3; ++c) p[c] = wsum > 0 ? float(acc[c] / wsum) : 0.0f;
            }
        }
    });
    return m;
}

Errors measure(const EnvMap& out, const EnvMap& avgTruth, const AnalyticEnv& env) {
    const Format f = out.format();
    const Grid g = out.grid();
    const int fw = out.faceWidth(), fh = out.faceHeight();
    const double cosCone = std::cos(5 * env.lobeWidthDeg * kPi<double> / 180.0);
    // Sums per output row, added in row order afterwards: the same result for any thread count.
    struct Sums {
        double se = 0, st = 0, sp = 0, stp = 0, lobeOut = 0, lobeTrue = 0, eOut = 0, eTrue = 0;
        double maxRelAvg = 0, maxRelPoint = 0;
    };
    const std::int64_t rows = std::int64_t(fh) * out.faceCount();
    std::vector<Sums> perRow(static_cast<std::size_t>(rows));
    parallelFor(rows, 0, [&](std::int64_t b, std::int64_t e, int) {
        for (std::int64_t r = b; r < e; ++r) {
            const int face = int(r / fh), y = int(r % fh);
            Sums& s = perRow[std::size_t(r)];
            for (int x = 0; x < fw; ++x) {
                const double omega = texelSolidAngle(f, g, out.size(), face, x, y);
                if (omega <= 0) continue;
                const Vec3d d = faceToDirection(f, face, gridCentre<double>(g, x, fw), gridCentre<double>(g, y, fh));
                const bool nearSun = glm::dot(d, env.lobeDir) > cosCone;
                const double lobe = env.lobe(d);
                for (int c = 0; c < 3; ++c) {
                    const double o = out.face(face).at(x, y)[c], t = avgTruth.face(face).at(x, y)[c];
                    const double tp = AnalyticEnv::smooth(d, c) + lobe;
                    s.se += omega * (o - t) * (o - t);
                    s.st += omega * t * t;
                    s.sp += omega * (o - tp) * (o - tp);
                    s.stp += omega * tp * tp;
                    if (t != 0) s.maxRelAvg = std::max(s.maxRelAvg, std::abs(o - t) / std::abs(t));
                    s.maxRelPoint = std::max(s.maxRelPoint, std::abs(o - tp) / std::abs(tp));
                    if (c == 0) {
                        s.eOut += omega * o;
                        s.eTrue += omega * t;
                        if (nearSun) {
                            s.lobeOut += omega * o;
                            s.lobeTrue += omega * t;
                        }
                    }
                }
            }
        }
    });
    Sums t;
    for (const Sums& s : perRow) {
        t.se += s.se;
        t.st += s.st;
        t.sp += s.sp;
        t.stp += s.stp;
        t.lobeOut += s.lobeOut;
        t.lobeTrue += s.lobeTrue;
        t.eOut += s.eOut;
        t.eTrue += s.eTrue;
        t.maxRelAvg = std::max(t.maxRelAvg, s.maxRelAvg);
        t.maxRelPoint = std::max(t.maxRelPoint, s.maxRelPoint);
    }
    Errors e;
    e.maxRelAvg = t.maxRelAvg;
    e.maxRelPoint = t.maxRelPoint;
    e.rmseAvg = std::sqrt(t.se / t.st);
    e.rmsePoint = std::sqrt(t.sp / t.stp);
    e.lobeEnergy = t.lobeTrue > 0 ? t.lobeOut / t.lobeTrue - 1 : 0;
    e.energy = t.eTrue > 0 ? t.eOut / t.eTrue - 1 : 0;
    return e;
}

Errors scoreOnOwnGrid(const EnvMap& out, const AnalyticEnv& env, int k) {
    return measure(out, averagedTruth(out.format(), out.size(), out.grid(), env, k), env);
}

}  // namespace envmap::bench
