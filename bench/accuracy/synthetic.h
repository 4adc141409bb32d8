// Synthetic environments with known values: the analytic truth behind the tests, the
// benchmarks and `envmap-bench`. Smooth low-order terms plus an optional small bright lobe
// (a "sun"), with closed-form integrals so energy can be checked without a reference map.
// Verification code, not part of the library (envmap_verify in bench/accuracy/CMakeLists.txt).
#pragma once

#include <envmap/envmap.h>
#include <envmap/mapping/latlong.h>
#include <envmap/parallel.h>

#include <algorithm>
#include <cmath>

namespace envmap {

struct AnalyticEnv {
    double lobePeak = 0.0;          // peak radiance of the lobe (0 = smooth only)
    double lobeWidthDeg = 3.0;      // lobe angular radius (1/e point), degrees
    Vec3d lobeDir = glm::normalize(Vec3d(0.3, 0.55, -0.78));

    // Smooth part in [0.2, 2.2]: spherical-harmonic-like terms up to degree 2, different per channel.
    static double smooth(const Vec3d& d, int channel) {
        const double a = 1.2 + 0.5 * d.x + 0.3 * d.y * d.y - 0.2 * d.z + 0.15 * d.x * d.z;
        return a * (1.0 + 0.1 * channel) + 0.05 * channel * d.y;
    }
    double lobe(const Vec3d& d) const {
        if (lobePeak == 0.0) return 0.0;
        const double w = lobeWidthDeg * kPi<double> / 180.0;
        const double c = glm::dot(glm::normalize(d), lobeDir);
        // exp(-(angle/w)^2) with angle^2 ~ 2 (1 - cos angle) near the centre. Below -746 exp
        // is exactly 0 in double; returning it directly skips libm's slow underflow path.
        const double x = -2.0 * (1.0 - c) / (w * w);
        return x < -746.0 ? 0.0 : lobePeak * std::exp(x);
    }
    double operator()(const Vec3d& d, int channel) const { return smooth(d, channel) + lobe(d); }

    // Closed-form integrals over the sphere: the smooth part of channel c is
    // 4 pi (1.2 + 0.1) (1 + 0.1 c) (the odd terms vanish, y^2 averages 1/3), and the lobe
    // 2 pi P int_{-1}^{1} exp(-2 (1 - t) / w^2) dt = pi P w^2 (1 - exp(-4 / w^2)).
    static double smoothIntegral(int channel) { return 4 * kPi<double> * 1.3 * (1.0 + 0.1 * channel); }
    double lobeIntegral() const {
        const double w = lobeWidthDeg * kPi<double> / 180.0;
        return kPi<double> * lobePeak * w * w * (1.0 - std::exp(-4.0 / (w * w)));
    }

    // Fills every texel of `m` with the value at its centre direction.
    void fill(EnvMap& m, int threads = 0) const {
        const int fw = m.faceWidth(), fh = m.faceHeight(), c = m.channels();
        parallelFor(std::int64_t(fh) * m.faceCount(), threads, [&](std::int64_t b, std::int64_t e, int) {
            for (std::int64_t r = b; r < e; ++r) {
                const int face = int(r / fh), y = int(r % fh);
                for (int x = 0; x < fw; ++x) {
                    const Vec3d d = faceToDirection(m.format(), face, gridCentre<double>(m.grid(), x, fw),
                                                    gridCentre<double>(m.grid(), y, fh));
                    float* p = m.face(face).at(x, y);
                    for (int k = 0; k < c; ++k) p[k] = float((*this)(d, k));
                }
            }
        });
    }
};

inline EnvMap makeAnalytic(Format f, int size, const AnalyticEnv& env, int channels = 3, Grid grid = Grid::Cell) {
    EnvMap m(f, size, channels, grid);
    env.fill(m);
    return m;
}

// A constant sky of 1 with a 0.5-degree sun of radiance 1e5 in direction normalize(0.4, 0.6,
// -0.7), its energy in the texel of a 1024 x 512 lat-long that holds the direction: the small
// bright source prefiltered lighting is measured on (docs/ibl.md; envmap-bench ibl and the tests).
inline EnvMap makeSmallBrightSun() {
    EnvMap m(Format::LatLong, 1024, 3, Grid::Cell);
    std::fill(m.storage().pixels().begin(), m.storage().pixels().end(), 1.0f);
    const Vec3d sun = glm::normalize(Vec3d(0.4, 0.6, -0.7));
    const FaceUV<double> p = latlong::toFace(sun);
    const int sx = int(p.u * 1024), sy = int(p.v * 512);
    const double sunOmega = 2 * kPi<double> * (1 - std::cos(0.25 * kPi<double> / 180));
    const double texel = latlong::texelSolidAngle(Grid::Cell, 1024, sx, sy);
    std::fill_n(m.face(0).at(sx, sy), 3, float(1.0 + 1e5 * sunOmega / texel));
    return m;
}

}  // namespace envmap
