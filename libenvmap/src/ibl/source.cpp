// The shared pieces of src/ibl/: the GGX lobe's energy and cutoff, the source cube as texels
// with exact solid angles, and the loop over an output cube's texels.
#include "ibl/ibl_internal.h"

#include "envmap/convert.h"
#include "envmap/error.h"
#include "envmap/formats.h"
#include "envmap/parallel.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace envmap::ibl {

namespace {

const std::vector<std::pair<double, double>>& gauss16() {
    static const std::vector<std::pair<double, double>> g = gaussLegendre(16);
    return g;
}

// ∫ over theta_h in [a, b] of D(cos th) cos(2 th) 2 pi sin(2 th) 2 dth: the lobe in l (theta_l =
// 2 theta_h, dl = 2 pi sin(theta_l) dtheta_l).
double lobeSegment(double alpha, double a, double b) {
    const auto& g = gauss16();
    const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
    double s = 0;
    for (const auto& [x, w] : g) {
        const double th = mid + half * x;
        const double c = std::cos(2.0 * th);
        if (c <= 0) continue;
        const double sn = std::sin(th), cs = std::cos(th), a2 = alpha * alpha, q = sn * sn + cs * cs * a2;
        s += w * a2 / (kPi<double> * q * q) * c * 4.0 * kPi<double> * std::sin(2.0 * th);
    }
    return s * half;
}

}  // namespace

std::vector<std::pair<double, double>> gaussLegendre(int n) {
    // Newton's iteration on the Legendre polynomial P_n from the Chebyshev guess (Numerical
    // Recipes, gauleg); nodes ascending, symmetric pairs set together.
    std::vector<std::pair<double, double>> r(std::size_t(std::max(n, 0)));
    for (int i = 0; i < (n + 1) / 2; ++i) {
        double z = std::cos(kPi<double> * (i + 0.75) / (n + 0.5)), dp = 0;
        for (int it = 0; it < 100; ++it) {
            double p0 = 1, p1 = 0;
            for (int j = 1; j <= n; ++j) {
                const double p2 = p1;
                p1 = p0;
                p0 = ((2.0 * j - 1.0) * z * p1 - (j - 1.0) * p2) / j;
            }
            dp = n * (z * p0 - p1) / (z * z - 1.0);
            const double dz = p0 / dp;
            z -= dz;
            if (std::abs(dz) < 1e-16) break;
        }
        const double w = 2.0 / ((1.0 - z * z) * dp * dp);
        r[std::size_t(i)] = {-z, w};
        r[std::size_t(n - 1 - i)] = {z, w};
    }
    return r;
}

double lobeEnergy(double alpha, double theta) {
    const double end = 0.5 * std::min(theta, 0.5 * kPi<double>);
    double s = 0, a = 0, b = std::max(alpha, 1e-6) / 64.0;
    while (a < end) {
        const double e = std::min(b, end);
        s += lobeSegment(alpha, a, e);
        a = e, b *= 2.0;
    }
    return s;
}

double lobeCutoffAngle(double alpha, double share) {
    const double full = 0.5 * kPi<double>;
    if (share <= 0) return full;
    const double total = lobeEnergy(alpha, full), keep = (1.0 - share) * total;
    double lo = 0, hi = full;
    for (int it = 0; it < 60; ++it) {
        const double m = 0.5 * (lo + hi);
        (lobeEnergy(alpha, m) >= keep ? hi : lo) = m;
    }
    return hi;
}

SourceTexels sourceTexels(const EnvMap& cube) {
    SourceTexels s;
    const int n = cube.faceWidth();
    s.size = n;
    s.tile = n >= 8 ? n / 8 : 1;
    s.tilesPerSide = (n + s.tile - 1) / s.tile;
    const std::size_t count = std::size_t(6) * std::size_t(n) * std::size_t(n);
    s.dir.resize(count), s.omega.resize(count), s.rgb.resize(count), s.cosineVector.resize(count), s.sinRadius.resize(count);
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const std::size_t i = s.index(f, x, y);
                s.dir[i] = cube::toDirection(f, gridCentre<double>(Grid::Cell, x, n), gridCentre<double>(Grid::Cell, y, n));
                s.omega[i] = cube::texelSolidAngle(Grid::Cell, n, x, y);
                const float* p = cube.face(f).at(x, y);
                s.rgb[i] = {p[0], p[1], p[2]};
                const double u0 = double(x) / n, u1 = double(x + 1) / n, v0 = double(y) / n, v1 = double(y + 1) / n;
                const Vec3d corner[4] = {cube::toDirection(f, u0, v0), cube::toDirection(f, u1, v0),
                                         cube::toDirection(f, u1, v1), cube::toDirection(f, u0, v1)};
                Vec3d phi(0.0);
                double cosMin = 1.0;
                for (int k = 0; k < 4; ++k) {
                    const Vec3d& a = corner[k];
                    const Vec3d& b = corner[(k + 1) % 4];
                    const Vec3d c = glm::cross(a, b);
                    const double len = glm::length(c);
                    phi += (0.5 * std::atan2(len, glm::dot(a, b)) / len) * c;
                    cosMin = std::min(cosMin, glm::dot(s.dir[i], a));
                }
                s.cosineVector[i] = glm::dot(phi, s.dir[i]) < 0 ? -phi : phi;
                s.sinRadius[i] = std::sqrt(std::max(0.0, 1.0 - cosMin * cosMin)) + 1e-12;
            }
    const int t = s.tilesPerSide;
    s.tileAxis.resize(std::size_t(6 * t * t)), s.tileRadius.resize(std::size_t(6 * t * t));
    for (int f = 0; f < 6; ++f)
        for (int ty = 0; ty < t; ++ty)
            for (int tx = 0; tx < t; ++tx) {
                const double u0 = double(tx * s.tile) / n, u1 = double(std::min(n, (tx + 1) * s.tile)) / n;
                const double v0 = double(ty * s.tile) / n, v1 = double(std::min(n, (ty + 1) * s.tile)) / n;
                const Vec3d axis = cube::toDirection(f, 0.5 * (u0 + u1), 0.5 * (v0 + v1));
                double r = 0;
                // Corners and edge midpoints: a tile spans at most 90 / 8 degrees, where the
                // farthest point of the (convex) spherical quadrilateral is a corner; the
                // midpoints and 1e-6 rad are margin.
                for (double u : {u0, 0.5 * (u0 + u1), u1})
                    for (double v : {v0, 0.5 * (v0 + v1), v1})
                        r = std::max(r, std::acos(std::clamp(glm::dot(axis, cube::toDirection(f, u, v)), -1.0, 1.0)));
                const std::size_t k = std::size_t((f * t + ty) * t + tx);
                s.tileAxis[k] = axis;
                s.tileRadius[k] = r + 1e-6;
            }
    return s;
}

EnvMap rgbCube(const EnvMap& src, int size, int threads) {
    ConvertOptions o;
    o.to = Format::Cube;
    o.size = size;
    o.grid = Grid::Cell;
    o.threads = threads;
    o.nan = NanPolicy::Repair;
    const double equivalent = visit(src.format(), [&](auto m) { return decltype(m)::cubeEquivalent(src.size()); });
    o.filter = equivalent >= size ? Filter::Area : Filter::Bilinear;
    const EnvMap c = convert(src, o);
    if (c.channels() == 3) return c;
    EnvMap out(Format::Cube, size, 3, Grid::Cell);
    const int ch = c.channels();
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                const float* s = c.face(f).at(x, y);
                float* d = out.face(f).at(x, y);
                if (ch <= 2) d[0] = d[1] = d[2] = s[0];
                else d[0] = s[0], d[1] = s[1], d[2] = s[2];
            }
    return out;
}

void forEachCubeTexel(EnvMap& out, int threads, const std::function<void(int, int, int, const Vec3d&, float*)>& fn) {
    const int n = out.faceWidth();
    parallelFor(std::int64_t(6) * n, threads, [&](std::int64_t begin, std::int64_t end, int) {
        for (std::int64_t r = begin; r < end; ++r) {
            const int f = int(r / n), y = int(r % n);
            for (int x = 0; x < n; ++x)
                fn(f, x, y, cube::toDirection(f, gridCentre<double>(Grid::Cell, x, n), gridCentre<double>(Grid::Cell, y, n)),
                   out.face(f).at(x, y));
        }
    }, 1);
}

}  // namespace envmap::ibl
