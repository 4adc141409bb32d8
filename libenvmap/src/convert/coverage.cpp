// Outside::Alpha: a disk format's texels get an alpha channel holding the fraction of their
// area inside the disk. The sphere map's and the dual paraboloid's domains are the unit disk
// of (2u - 1, 2v - 1) (their Mapping::inDomain), so the fraction is the area of the unit disk
// within the texel's rectangle over the rectangle's area, in closed form:
//   area(disk within [x0, x1] x [y0, y1]) = F(x1, y1) - F(x0, y1) - F(x1, y0) + F(x0, y0),
// where F(x, y) = sign(x) sign(y) Q(|x|, |y|) and Q(a, b) is the disk's area within [0, a] x [0, b]:
//   Q(a, b) = b min(a, s) + [G(x)] from s to a (where a > s), s = sqrt(1 - b^2),
//   G(x) = (x sqrt(1 - x^2) + asin x) / 2 = the integral of sqrt(1 - x^2),
// with a and b clamped to [0, 1].
#include "envmap/error.h"
#include "envmap/formats.h"
#include "kernels.h"

#include <algorithm>
#include <cmath>

namespace envmap::detail {

namespace {

double quadrantArea(double a, double b) {
    a = std::min(a, 1.0), b = std::min(b, 1.0);
    const double s = std::sqrt(std::max(0.0, 1.0 - b * b));
    if (a <= s) return a * b;
    auto g = [](double x) { return 0.5 * (x * std::sqrt(std::max(0.0, 1.0 - x * x)) + std::asin(x)); };
    return b * s + g(a) - g(s);
}

double signedArea(double x, double y) {
    const double q = quadrantArea(std::abs(x), std::abs(y));
    return (x < 0) != (y < 0) ? -q : q;
}

}  // namespace

double diskCoverage(Grid grid, int n, int x, int y) {
    const Vec2d bu = gridTexelBounds<double>(grid, x, n), bv = gridTexelBounds<double>(grid, y, n);
    const double x0 = 2 * bu.x - 1, x1 = 2 * bu.y - 1, y0 = 2 * bv.x - 1, y1 = 2 * bv.y - 1;
    const double area = (x1 - x0) * (y1 - y0);
    if (area <= 0) return 0;
    // Wholly inside (the farthest corner in the disk) or outside (the nearest point beyond
    // it): 1 and 0 exactly, not the differences of four areas rounded.
    const double fx = std::max(std::abs(x0), std::abs(x1)), fy = std::max(std::abs(y0), std::abs(y1));
    if (fx * fx + fy * fy <= 1) return 1;
    const double nx = x0 > 0 ? x0 : x1 < 0 ? -x1 : 0, ny = y0 > 0 ? y0 : y1 < 0 ? -y1 : 0;
    if (nx * nx + ny * ny >= 1) return 0;
    const double inside = signedArea(x1, y1) - signedArea(x0, y1) - signedArea(x1, y0) + signedArea(x0, y0);
    return std::clamp(inside / area, 0.0, 1.0);
}

EnvMap withCoverageAlpha(const EnvMap& map) {
    if (!visit(map.format(), [](auto m) { return decltype(m)::disk; })) return map;
    const int c = map.channels(), n = map.faceWidth();
    if (map.faceHeight() != n) throw Error(Error::Kind::Internal, "withCoverageAlpha: a disk's faces are square");
    const bool hasAlpha = c == 2 || c == 4;
    const int out = hasAlpha ? c : c + 1;
    EnvMap r(map.format(), map.size(), out, map.grid());
    r.setLayout(map.layout());
    std::vector<float> coverage(std::size_t(n) * std::size_t(n));
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) coverage[std::size_t(y) * n + x] = float(diskCoverage(map.grid(), n, x, y));
    for (int f = 0; f < map.faceCount(); ++f)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const float* s = map.face(f).at(x, y);
                float* d = r.face(f).at(x, y);
                const float a = coverage[std::size_t(y) * n + x];
                for (int k = 0; k < c; ++k) d[k] = a > 0 ? s[k] : 0.0f;
                d[out - 1] = hasAlpha ? s[c - 1] * a : a;
            }
    return r;
}

}  // namespace envmap::detail
