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
    // Each texel's ∫ y_lm over its footprint, by the 3 x 3 Gauss-Legendre rule in the face's
    // (u, v) weighted by the format's solid-angle density, the weights then scaled to the
    // texel's exact solid angle. The basis is a polynomial of degree 2 and the density smooth
    // within a texel for every format but across the octahedral folds and the sphere map's
    // rim, so the rule's error is of order (texel width)^6: the coefficients are those of the
    // map as the piecewise-constant function its texels define, to rounding (tested by
    // refinement: a map and its 2 x 2 nearest enlargement give the same coefficients).
    constexpr double kNode = 0.7745966692414834;  // sqrt(3 / 5)
    constexpr double kGauss[3][2] = {{-kNode, 5.0 / 9.0}, {0.0, 8.0 / 9.0}, {kNode, 5.0 / 9.0}};
    // One partial sum per row, added in row order: the result does not depend on `threads`.
    std::vector<ShCoefficients> rows(std::size_t(faces) * std::size_t(h));
    visit(map.format(), [&](auto m) {
        using M = decltype(m);
        parallelFor(std::int64_t(faces) * h, threads, [&](std::int64_t begin, std::int64_t end, int) {
            for (std::int64_t r = begin; r < end; ++r) {
                const int f = int(r / h), y = int(r % h);
                ShCoefficients& acc = rows[std::size_t(r)];
                const Vec2d vb = gridTexelBounds<double>(g, y, h);
                for (int x = 0; x < w; ++x) {
                    const double omega = M::texelSolidAngle(g, map.size(), x, y);
                    if (!(omega > 0)) continue;
                    const float* p = map.face(f).at(x, y);
                    Vec3d value = ch <= 2 ? Vec3d(p[0]) : Vec3d(p[0], p[1], p[2]);
                    for (int k = 0; k < 3; ++k)
                        if (!std::isfinite(value[k])) value[k] = 0;
                    const Vec2d ub = gridTexelBounds<double>(g, x, w);
                    std::array<double, 9> integral{};
                    double weight = 0;
                    for (const auto& gv : kGauss)
                        for (const auto& gu : kGauss) {
                            const double u = 0.5 * (ub.x + ub.y) + 0.5 * (ub.y - ub.x) * gu[0];
                            const double v = 0.5 * (vb.x + vb.y) + 0.5 * (vb.y - vb.x) * gv[0];
                            if (!M::inDomain(u, v)) continue;
                            const double wk = gu[1] * gv[1] * M::solidAngleDensity(u, v);
                            if (!(wk > 0)) continue;
                            const std::array<double, 9> b = shBasis(glm::normalize(M::toDirection(f, u, v)));
                            for (int i = 0; i < 9; ++i) integral[std::size_t(i)] += wk * b[std::size_t(i)];
                            weight += wk;
                        }
                    if (!(weight > 0)) {  // a rim texel whose nodes all lie outside: its centre
                        integral = shBasis(glm::normalize(M::toDirection(f, gridCentre<double>(g, x, w), gridCentre<double>(g, y, h))));
                        weight = 1;
                    }
                    const double scale = omega / weight;
                    for (int i = 0; i < 9; ++i) acc.c[std::size_t(i)] += value * (integral[std::size_t(i)] * scale);
                }
            }
        });
    });
    ShCoefficients sum;
    for (const ShCoefficients& r : rows)
        for (int i = 0; i < 9; ++i) sum.c[std::size_t(i)] += r.c[std::size_t(i)];
    return sum;
}

ShCoefficients projectSh(const std::function<Vec3d(const Vec3d&)>& radiance, int nodes) {
    if (!radiance) throw Error(Error::Kind::Usage, "SH projection: no function given");
    if (nodes < 2 || nodes > 4096) throw Error(Error::Kind::Usage, "SH projection: nodes must lie in [2, 4096]");
    // z = cos(theta) by Gauss-Legendre on [-1, 0] and on [0, 1] (nodes each), phi by the
    // rectangle rule of 2 nodes points (exact for trigonometric polynomials of degree below
    // 2 nodes): the product with dOmega = dz dphi is exact for every polynomial of x, y, z of
    // degree below 2 nodes on each hemisphere, so for a basis function (degree 2) times a
    // radiance that is such a polynomial per hemisphere of z (a constant, z, max(0, z)).
    const std::vector<std::pair<double, double>> gl = ibl::gaussLegendre(nodes);
    const int nPhi = 2 * nodes;
    ShCoefficients sum;
    for (int half = 0; half < 2; ++half)
        for (const auto& [t, wt] : gl) {
            const double z = 0.5 * (t + (half == 0 ? -1.0 : 1.0)), s = std::sqrt(std::max(0.0, (1.0 - z) * (1.0 + z)));
            for (int k = 0; k < nPhi; ++k) {
                const double phi = 2.0 * kPi<double> * (k + 0.5) / nPhi;
                const Vec3d d{s * std::cos(phi), s * std::sin(phi), z};
                const double wk = 0.5 * wt * 2.0 * kPi<double> / nPhi;
                const Vec3d value = radiance(d);
                const std::array<double, 9> b = shBasis(d);
                for (int i = 0; i < 9; ++i) sum.c[std::size_t(i)] += value * (b[std::size_t(i)] * wk);
            }
        }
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
