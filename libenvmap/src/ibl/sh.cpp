// Spherical harmonics of order 2 (ibl.h): projection of a map of any format with its exact
// texel solid angles, windows, and Lambertian irradiance (Ramamoorthi and Hanrahan 2001).
#include "envmap/ibl.h"

#include "ibl/ibl_internal.h"

#include "envmap/convert.h"
#include "envmap/error.h"
#include "envmap/formats.h"
#include "envmap/parallel.h"

#include <cmath>

namespace envmap {

namespace {

// The constants of Ramamoorthi and Hanrahan 2001, eq. 3, exactly.
const double kY0 = std::sqrt(1.0 / (4.0 * kPi<double>));
const double kY1 = std::sqrt(3.0 / (4.0 * kPi<double>));
const double kY2 = std::sqrt(15.0 / (4.0 * kPi<double>));
const double kY20 = std::sqrt(5.0 / (16.0 * kPi<double>));
const double kY22 = std::sqrt(15.0 / (16.0 * kPi<double>));

int bandOf(int i) { return i == 0 ? 0 : i < 4 ? 1 : 2; }

}  // namespace

std::array<double, 9> shBasis(const Vec3d& d) {
    const double x = d.x, y = d.y, z = d.z;
    return {kY0,         kY1 * y,     kY1 * z,  kY1 * x, kY2 * x * y, kY2 * y * z, kY20 * (3.0 * z * z - 1.0),
            kY2 * x * z, kY22 * (x * x - y * y)};
}

ShCoefficients projectSh(const EnvMap& map, int threads) {
    if (map.empty()) throw Error(Error::Kind::Usage, "SH projection: the map is empty");
    // The coefficients are in libenvmap's frame: a map in another convention (convention.h)
    // is brought into it first (its texels permuted where they can be).
    if (map.convention() != Convention::OpenGl) return projectSh(inConvention(map, Convention::OpenGl, threads), threads);
    const int faces = map.faceCount(), w = map.faceWidth(), h = map.faceHeight(), ch = map.channels();
    const Grid g = map.grid();
    // One partial sum per row, added in row order: the result does not depend on `threads`.
    std::vector<ShCoefficients> rows(std::size_t(faces) * std::size_t(h));
    visit(map.format(), [&](auto m) {
        using M = decltype(m);
        parallelFor(std::int64_t(faces) * h, threads, [&](std::int64_t begin, std::int64_t end, int) {
            for (std::int64_t r = begin; r < end; ++r) {
                const int f = int(r / h), y = int(r % h);
                ShCoefficients& acc = rows[std::size_t(r)];
                const double v = gridCentre<double>(g, y, h);
                for (int x = 0; x < w; ++x) {
                    const double omega = M::texelSolidAngle(g, map.size(), x, y);
                    if (!(omega > 0)) continue;
                    const float* p = map.face(f).at(x, y);
                    Vec3d value = ch <= 2 ? Vec3d(p[0]) : Vec3d(p[0], p[1], p[2]);
                    for (int k = 0; k < 3; ++k)
                        if (!std::isfinite(value[k])) value[k] = 0;
                    const Vec3d d = glm::normalize(M::toDirection(f, gridCentre<double>(g, x, w), v));
                    const std::array<double, 9> b = shBasis(d);
                    for (int i = 0; i < 9; ++i) acc.c[std::size_t(i)] += value * (b[std::size_t(i)] * omega);
                }
            }
        });
    });
    ShCoefficients sum;
    for (const ShCoefficients& r : rows)
        for (int i = 0; i < 9; ++i) sum.c[std::size_t(i)] += r.c[std::size_t(i)];
    return sum;
}

ShCoefficients condonShortleyPhase(const ShCoefficients& sh) {
    ShCoefficients r = sh;
    for (int i : {1, 3, 5, 7}) r.c[std::size_t(i)] = -r.c[std::size_t(i)];  // m = -1, 1 of bands 1 and 2
    return r;
}

std::array<double, 3> shWindowFactors(ShWindow window) {
    std::array<double, 3> w{1.0, 1.0, 1.0};
    for (int l = 1; l <= 2; ++l) {
        const double t = kPi<double> * l / 3.0;  // pi l / (l_max + 1)
        if (window == ShWindow::Hann) w[std::size_t(l)] = 0.5 * (1.0 + std::cos(t));
        else if (window == ShWindow::Lanczos) w[std::size_t(l)] = std::sin(t) / t;
    }
    return w;
}

ShCoefficients windowSh(const ShCoefficients& sh, ShWindow window) {
    const std::array<double, 3> w = shWindowFactors(window);
    ShCoefficients r = sh;
    for (int i = 0; i < 9; ++i) r.c[std::size_t(i)] *= w[std::size_t(bandOf(i))];
    return r;
}

ShCoefficients shIrradianceCoefficients(const ShCoefficients& radiance) {
    ShCoefficients r = radiance;
    for (int i = 0; i < 9; ++i) r.c[std::size_t(i)] *= kShCosineBands[std::size_t(bandOf(i))] / kPi<double>;
    return r;
}

Vec3d shIrradiance(const ShCoefficients& radiance, const Vec3d& n) {
    const ShCoefficients c = shIrradianceCoefficients(radiance);
    const std::array<double, 9> b = shBasis(n);
    Vec3d e(0.0);
    for (int i = 0; i < 9; ++i) e += c.c[std::size_t(i)] * b[std::size_t(i)];
    return e;
}

EnvMap irradianceCubeFromSh(const ShCoefficients& radiance, int size, int threads) {
    if (size <= 0) throw Error(Error::Kind::Usage, "the irradiance cube's face size must be positive");
    EnvMap out(Format::Cube, size, 3, Grid::Cell);
    const ShCoefficients c = shIrradianceCoefficients(radiance);
    ibl::forEachCubeTexel(out, threads, [&](int, int, int, const Vec3d& d, float* o) {
        const std::array<double, 9> b = shBasis(d);
        Vec3d e(0.0);
        for (int i = 0; i < 9; ++i) e += c.c[std::size_t(i)] * b[std::size_t(i)];
        for (int k = 0; k < 3; ++k) o[k] = float(std::max(0.0, e[k]));
    });
    return out;
}

}  // namespace envmap
