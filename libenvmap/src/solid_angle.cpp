// Exact texel solid angles (derivations in envmap/mapping/solid_angle.h).
#include "envmap/mapping/solid_angle.h"

#include "solid_angle_internal.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace envmap {

namespace {

constexpr double kPiD = kPi<double>;

// An interval of one axis, with its width and the sum of its ends computed without
// cancellation by the caller.
struct Seg {
    double lo, hi, w, sum;
};

// --- cube ------------------------------------------------------------------------------

// Solid angle of the spherical triangle with (unnormalised) corners a, b, c whose triple
// product is `det` (> 0), after van Oosterom and Strackee (1983).
double triangle(const Vec3d& a, const Vec3d& b, const Vec3d& c, double det) {
    const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
    const double den = la * lb * lc + glm::dot(a, b) * lc + glm::dot(a, c) * lb + glm::dot(b, c) * la;
    return 2.0 * std::atan2(det, den);
}

// The rectangle [x0, x1] x [y0, y1] of the plane z = 1 as two spherical triangles; `det`
// is the triple product of either triangle's corners, (x1 - x0)(y1 - y0), given by the caller
// without the cancellation of the differences.
double planeRectangleSolidAngle(double x0, double x1, double y0, double y1, double det) {
    const Vec3d p00(x0, y0, 1.0), p10(x1, y0, 1.0), p11(x1, y1, 1.0), p01(x0, y1, 1.0);
    return triangle(p00, p10, p11, det) + triangle(p00, p11, p01, det);
}

// --- Gauss-Legendre ----------------------------------------------------------------------

template <int M> struct GaussLegendre {
    std::array<double, M> x{}, w{}, oneMinus{}, onePlus{};
    GaussLegendre() {
        // Newton on P_M from Chebyshev guesses; nodes ascending.
        for (int i = 0; i < M; ++i) {
            double z = -std::cos(kPiD * (i + 0.75) / (M + 0.5));
            double dp = 1;
            for (int it = 0; it < 100; ++it) {
                double p0 = 1, p1 = z;
                for (int k = 2; k <= M; ++k) {
                    const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
                    p0 = p1;
                    p1 = p2;
                }
                dp = M * (z * p1 - p0) / (z * z - 1);
                const double dz = p1 / dp;
                z -= dz;
                if (std::abs(dz) < 1e-17) break;
            }
            x[i] = z;
            w[i] = 2 / ((1 - z * z) * dp * dp);
        }
        for (int i = 0; i < M; ++i) {
            // 1 -+ x without cancellation, using the symmetry of the nodes.
            oneMinus[i] = x[i] <= 0 ? 1 - x[i] : 1 + x[M - 1 - i];
            onePlus[i] = x[i] >= 0 ? 1 + x[i] : 1 - x[M - 1 - i];
        }
    }
};

template <int M> const GaussLegendre<M>& gaussLegendre() {
    static const GaussLegendre<M> g;
    return g;
}

// --- the two disk densities ----------------------------------------------------------------
//
// Pieces are given in integer-scaled coordinates (the disk has radius R = d); each returns a
// solid angle.

// alpha - sin(alpha) for alpha in [0, pi], without cancellation for small alpha.
double alphaMinusSin(double a) {
    if (a > 1.0) return a - std::sin(a);
    const double a2 = a * a;
    double term = a * a2 / 6.0, sum = 0.0;
    for (int k = 1; k < 12; ++k) {  // a^(2k+1) / (2k+1)!, alternating; 11 terms reach 1e-17 at a = 1
        sum += (k % 2 ? term : -term);
        term *= a2 / double((2 * k + 2) * (2 * k + 3));
    }
    return sum;
}

struct SphereDensity {
    static double rect(const Seg& x, const Seg& y, double R) { return 4.0 * (x.w / R) * (y.w / R); }
    // Trapezoid {p <= x <= q, y0 <= y <= y0 + delta(x)}, delta linear from dp to dq.
    static double trapezoid(double, double, double w, double, double dp, double dq, double R) {
        return 2.0 * (w / R) * ((dp + dq) / R);
    }
    // Circular segment of half-angle a of the unit circle: area (2a - sin 2a) / 2.
    static double segment(double a) { return 2.0 * alphaMinusSin(2.0 * a); }
};

template <int kNodes> struct ParaboloidDensityT {

    // D(x; y) = alpha(x1) A(x1) - alpha(x0) A(x0), alpha(x) = x / sqrt(1+x^2),
    // A(x) = atan(y1 beta(x)) - atan(y0 beta(x)), beta(x) = 1 / sqrt(1+x^2): one half of the
    // four-corner difference of G, in a form whose terms do not cancel.
    static double halfDifference(const Seg& x, const Seg& y) {
        const double b0 = 1.0 / std::sqrt(1.0 + x.lo * x.lo), b1 = 1.0 / std::sqrt(1.0 + x.hi * x.hi);
        const double k = y.lo * y.hi;
        const double q0 = 1.0 + k * b0 * b0, q1 = 1.0 + k * b1 * b1;
        const double t0 = y.w * b0 / q0, t1 = y.w * b1 / q1;  // tan A(x0), tan A(x1)
        const double A1 = std::atan(t1);
        // beta1 - beta0 = -(x1 - x0)(x1 + x0) beta0^2 beta1^2 / (beta0 + beta1)
        const double db = -x.w * x.sum * b0 * b0 * b1 * b1 / (b0 + b1);
        const double dt = y.w * db * (1.0 - k * b0 * b1) / (q0 * q1);
        const double dA = std::atan2(dt, 1.0 + t0 * t1);
        // alpha = sin(atan x): alpha1 - alpha0 = 2 cos(mean angle) sin(half the difference)
        const double th0 = std::atan(x.lo), th1 = std::atan(x.hi);
        const double dth = std::atan2(x.w, 1.0 + x.lo * x.hi);
        const double da = 2.0 * std::cos(0.5 * (th0 + th1)) * std::sin(0.5 * dth);
        return da * A1 + x.lo * b0 * dA;
    }

    static double rectUnscaled(const Seg& x, const Seg& y) {
        return 2.0 * (halfDifference(x, y) + halfDifference(y, x));
    }
    static double rect(const Seg& x, const Seg& y, double R) {
        return rectUnscaled({x.lo / R, x.hi / R, x.w / R, x.sum / R}, {y.lo / R, y.hi / R, y.w / R, y.sum / R});
    }

    // Integral over y from y0 to y0 + delta of 4 / (a2 + y^2)^2, a2 = 1 + x^2 (unscaled).
    static double inner(double a2, double y0, double delta) {
        const double a = std::sqrt(a2), L = y0 + delta;
        return 2.0 * delta * (a2 - L * y0) / (a2 * (a2 + L * L) * (a2 + y0 * y0)) +
               2.0 * std::atan2(delta * a, a2 + L * y0) / (a2 * a);
    }

    static double trapezoid(double p, double, double w, double y0, double dp, double dq, double R) {
        const auto& g = gaussLegendre<kNodes>();
        const double ys = y0 / R, ws = w / R, ps = p / R, dps = dp / R, dqs = dq / R;
        double sum = 0.0;
        for (int i = 0; i < kNodes; ++i) {
            const double x = ps + 0.5 * ws * g.onePlus[i];
            const double delta = 0.5 * (dps * g.oneMinus[i] + dqs * g.onePlus[i]);
            sum += g.w[i] * inner(1.0 + x * x, ys, delta);
        }
        return 0.5 * ws * sum;
    }

    // Segment of half-angle a: in polar coordinates about the centre, the radial integral
    // from the chord (distance cos(a) / cos(phi)) to the rim is closed, leaving
    //   int_{-a}^{a} sin(a - phi) sin(a + phi) / (cos^2 phi + cos^2 a) dphi.
    static double segment(double a) {
        const auto& g = gaussLegendre<kNodes>();
        const double ca = std::cos(a), ca2 = ca * ca;
        double sum = 0.0;
        for (int i = 0; i < kNodes; ++i) {
            const double c = std::cos(a * g.x[i]);
            sum += g.w[i] * std::sin(a * g.oneMinus[i]) * std::sin(a * g.onePlus[i]) / (c * c + ca2);
        }
        return a * sum;
    }
};
using ParaboloidDensity = ParaboloidDensityT<20>;

// A piece of a texel in the first quadrant, 0 <= A0 < A1 <= R, 0 <= B0 < B1 <= R (integers).
template <class D> double quadrantPiece(double A0, double A1, double B0, double B1, double R) {
    const double R2 = R * R;
    const Seg ys{B0, B1, B1 - B0, B0 + B1};
    if (A1 * A1 + B1 * B1 <= R2) return D::rect({A0, A1, A1 - A0, A0 + A1}, ys, R);
    if (A0 * A0 + B0 * B0 >= R2) return 0.0;
    const double xa = std::sqrt(R2 - B1 * B1);  // where the rim leaves the top edge
    const double xb = std::sqrt(R2 - B0 * B0);  // and meets the bottom edge
    double total = 0.0;
    // Left of xa the texel is full height.
    const bool pIsA = !(xa > A0);
    double p, dp;  // start of the curved part and the rim's height above B0 there
    if (!pIsA) {
        const double w = (R2 - B1 * B1 - A0 * A0) / (xa + A0);
        total += D::rect({A0, xa, w, A0 + xa}, ys, R);
        p = xa;
        dp = B1 - B0;
    } else {
        p = A0;
        dp = (R2 - A0 * A0 - B0 * B0) / (std::sqrt(R2 - A0 * A0) + B0);
    }
    const bool qIsA = xb > A1;  // (xb == A1: the corner is on the rim, dq = 0)
    double q, dq;
    if (!qIsA) {
        q = xb;
        dq = 0.0;
    } else {
        q = A1;
        dq = (R2 - A1 * A1 - B0 * B0) / (std::sqrt(R2 - A1 * A1) + B0);
    }
    double w;  // q - p, each case from exact numerators
    if (pIsA && qIsA) w = A1 - A0;
    else if (!pIsA && qIsA) w = (A1 * A1 + B1 * B1 - R2) / (A1 + xa);
    else if (pIsA && !qIsA) w = (R2 - B0 * B0 - A0 * A0) / (xb + A0);
    else w = (B1 - B0) * (B1 + B0) / (xa + xb);
    if (!(w > 0.0)) return total;
    total += D::trapezoid(p, q, w, B0, dp, dq, R);
    // The circular segment between the chord (p, B0+dp) - (q, B0+dq) and the rim.
    const double sp = B0 + dp, sq = B0 + dq;
    const double drop = w * (p + q) / (sp + sq);  // s(p) - s(q) = (q^2 - p^2) / (s(p) + s(q))
    const double chord = std::hypot(w, drop);
    const double a = std::asin(std::min(1.0, chord / (2.0 * R)));
    total += D::segment(a);
    return total;
}

template <class D> double diskSpan(TexelSpan sx, TexelSpan sy) {
    const double R = double(sx.d);
    switch (diskCoverage(sx, sy)) {
        case DiskCoverage::Outside: return 0.0;
        case DiskCoverage::Inside: return D::rect({double(sx.a0), double(sx.a1), double(sx.a1 - sx.a0), double(sx.a0 + sx.a1)},
                                                  {double(sy.a0), double(sy.a1), double(sy.a1 - sy.a0), double(sy.a0 + sy.a1)}, R);
        case DiskCoverage::Partial: break;
    }
    // Split at the axes into first-quadrant pieces (mirroring is exact on integers).
    std::array<std::pair<double, double>, 2> px{}, py{};
    int nx = 0, ny = 0;
    auto split = [](TexelSpan s, std::array<std::pair<double, double>, 2>& out, int& n) {
        if (s.a0 >= 0) out[n++] = {double(s.a0), double(s.a1)};
        else if (s.a1 <= 0) out[n++] = {double(-s.a1), double(-s.a0)};
        else {
            out[n++] = {0.0, double(-s.a0)};
            out[n++] = {0.0, double(s.a1)};
        }
    };
    split(sx, px, nx);
    split(sy, py, ny);
    double total = 0.0;
    for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j) total += quadrantPiece<D>(px[i].first, px[i].second, py[j].first, py[j].second, R);
    return total;
}

// Canonical representative of a texel of a square face under the face's symmetries (mirror in
// x, mirror in y, swap x and y), so that symmetric texels get bit-identical values.
void canonicalSquare(int n, int& x, int& y) {
    x = std::min(x, n - 1 - x);
    y = std::min(y, n - 1 - y);
    if (x > y) std::swap(x, y);
}

}  // namespace

DiskCoverage diskCoverage(TexelSpan sx, TexelSpan sy) {
    const std::int64_t R2 = sx.d * sx.d;
    const std::int64_t fx = std::max(std::abs(sx.a0), std::abs(sx.a1)), fy = std::max(std::abs(sy.a0), std::abs(sy.a1));
    if (fx * fx + fy * fy <= R2) return DiskCoverage::Inside;
    const std::int64_t nx = (sx.a0 <= 0 && sx.a1 >= 0) ? 0 : std::min(std::abs(sx.a0), std::abs(sx.a1));
    const std::int64_t ny = (sy.a0 <= 0 && sy.a1 >= 0) ? 0 : std::min(std::abs(sy.a0), std::abs(sy.a1));
    if (nx * nx + ny * ny >= R2) return DiskCoverage::Outside;
    return DiskCoverage::Partial;
}

namespace cube {

double spanSolidAngle(TexelSpan sx, TexelSpan sy) {
    return planeRectangleSolidAngle(sx.lo(), sx.hi(), sy.lo(), sy.hi(), sx.width() * sy.width());
}

double texelSolidAngle(Grid g, int n, int x, int y) {
    canonicalSquare(n, x, y);
    return spanSolidAngle(texelSpan(g, x, n), texelSpan(g, y, n));
}

}  // namespace cube

namespace eac {

double spanSolidAngle(TexelSpan sx, TexelSpan sy) {
    const double q = 0.25 * kPiD;
    auto corners = [q](TexelSpan sp, double& lo, double& hi, double& width) {
        const double x0 = q * sp.lo(), x1 = q * sp.hi();
        lo = std::tan(x0);
        hi = std::tan(x1);
        width = std::sin(q * sp.width()) / (std::cos(x0) * std::cos(x1));
    };
    double x0, x1, wx, y0, y1, wy;
    corners(sx, x0, x1, wx);
    corners(sy, y0, y1, wy);
    return planeRectangleSolidAngle(x0, x1, y0, y1, wx * wy);
}

double texelSolidAngle(Grid g, int n, int x, int y) {
    canonicalSquare(n, x, y);
    return spanSolidAngle(texelSpan(g, x, n), texelSpan(g, y, n));
}

}  // namespace eac

namespace latlong {

double texelSolidAngle(Grid g, int width, int x, int y) {
    const int height = width / 2;
    const TexelSpan su = texelSpan(g, x, width), sv = texelSpan(g, y, height);
    const double dlon = kPiD * double(su.a1 - su.a0) / double(su.d);          // 2 pi du
    const double halfDlat = 0.25 * kPiD * double(sv.a1 - sv.a0) / double(sv.d);  // (pi/2) dt / 2
    // cos(mid-latitude) = sin(mid-colatitude); colatitude = (pi/2)(1 - |t_mid|), t_mid = sum/(2d)
    const double colat = 0.25 * kPiD * double(2 * sv.d - std::abs(sv.a0 + sv.a1)) / double(sv.d);
    return dlon * 2.0 * std::sin(colat) * std::sin(halfDlat);
}

double anisotropy(Grid g, int width, double cosLat) {
    const int height = width / 2;
    const double wspan = (g == Grid::Cell || width <= 1) ? width : width - 1;
    const double hspan = (g == Grid::Cell || height <= 1) ? height : height - 1;
    const double across = 2.0 * kPiD * cosLat / wspan, along = kPiD / hspan;
    const double lo = std::min(across, along), hi = std::max(across, along);
    return lo > 0.0 ? hi / lo : std::numeric_limits<double>::infinity();
}

}  // namespace latlong

namespace sphere {

double spanSolidAngle(TexelSpan sx, TexelSpan sy) { return diskSpan<SphereDensity>(sx, sy); }

double texelSolidAngle(Grid g, int n, int x, int y) {
    canonicalSquare(n, x, y);
    return spanSolidAngle(texelSpan(g, x, n), texelSpan(g, y, n).mirrored());
}

}  // namespace sphere

namespace paraboloid {

double spanSolidAngle(TexelSpan sx, TexelSpan sy) { return diskSpan<ParaboloidDensity>(sx, sy); }

double texelSolidAngle(Grid g, int n, int x, int y) {
    canonicalSquare(n, x, y);
    return spanSolidAngle(texelSpan(g, x, n), texelSpan(g, y, n).mirrored());
}

}  // namespace paraboloid

namespace octahedral {

namespace {

struct IPoint {
    std::int64_t x, y;
};

// Solid angle of the convex polygon pts[0..n) of the first quadrant of the square (integer
// coordinates over d) lying on one side of the diamond x + y = d: `upper` puts it on the
// octahedron face (x, y, d - x - y), else on (d - y, d - x, d - x - y).
double polygonSolidAngle(const IPoint* pts, int n, std::int64_t d, bool upper) {
    if (n < 3) return 0.0;
    auto lift = [&](IPoint p) -> std::array<std::int64_t, 3> {
        if (upper) return {p.x, p.y, d - p.x - p.y};
        return {d - p.y, d - p.x, d - p.x - p.y};
    };
    auto len = [](const std::array<std::int64_t, 3>& a) {
        return std::sqrt(double(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]));
    };
    auto dot = [](const std::array<std::int64_t, 3>& a, const std::array<std::int64_t, 3>& b) {
        return double(a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
    };
    const auto a = lift(pts[0]);
    const double la = len(a);
    double total = 0.0;
    for (int i = 1; i + 1 < n; ++i) {
        // Triple product = d x twice the triangle's area in (x, y) (header comment).
        const std::int64_t area2 = (pts[i].x - pts[0].x) * (pts[i + 1].y - pts[0].y) -
                                   (pts[i].y - pts[0].y) * (pts[i + 1].x - pts[0].x);
        if (area2 == 0) continue;
        const auto b = lift(pts[i]), c = lift(pts[i + 1]);
        const double lb = len(b), lc = len(c);
        const double det = double(d) * double(area2 < 0 ? -area2 : area2);
        const double den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
        total += 2.0 * std::atan2(det, den);
    }
    return total;
}

// Clips the convex polygon in[0..n) to x + y <= d (keepBelow) or >= d; vertices stay integer
// because the polygon's edges are axis-parallel or on the diamond.
int clipDiamond(const IPoint* in, int n, std::int64_t d, bool keepBelow, IPoint* out) {
    int m = 0;
    auto side = [&](IPoint p) { return keepBelow ? d - p.x - p.y : p.x + p.y - d; };  // >= 0: kept
    for (int i = 0; i < n; ++i) {
        const IPoint p = in[i], q = in[(i + 1) % n];
        const std::int64_t sp = side(p), sq = side(q);
        if (sp >= 0) out[m++] = p;
        if ((sp > 0 && sq < 0) || (sp < 0 && sq > 0)) {
            // The crossing of an axis-parallel edge with x + y = d.
            if (p.x == q.x) out[m++] = {p.x, d - p.x};
            else out[m++] = {d - p.y, p.y};
        }
    }
    return m;
}

// The rectangle [x0, x1] x [y0, y1] of the first quadrant (0 <= x0 < x1, 0 <= y0 < y1).
double quadrantSolidAngle(std::int64_t x0, std::int64_t x1, std::int64_t y0, std::int64_t y1, std::int64_t d) {
    const IPoint rect[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    IPoint piece[8];
    double total = 0.0;
    if (x0 + y0 < d) total += polygonSolidAngle(piece, clipDiamond(rect, 4, d, true, piece), d, true);
    if (x1 + y1 > d) total += polygonSolidAngle(piece, clipDiamond(rect, 4, d, false, piece), d, false);
    return total;
}

}  // namespace

double spanSolidAngle(TexelSpan sx, TexelSpan sy) {
    // The parts of each axis' span on either side of 0, reflected into the first quadrant.
    std::int64_t xs[2][2], ys[2][2];
    int nx = 0, ny = 0;
    if (sx.a1 > 0) { xs[nx][0] = std::max<std::int64_t>(sx.a0, 0); xs[nx++][1] = sx.a1; }
    if (sx.a0 < 0) { xs[nx][0] = std::max<std::int64_t>(-sx.a1, 0); xs[nx++][1] = -sx.a0; }
    if (sy.a1 > 0) { ys[ny][0] = std::max<std::int64_t>(sy.a0, 0); ys[ny++][1] = sy.a1; }
    if (sy.a0 < 0) { ys[ny][0] = std::max<std::int64_t>(-sy.a1, 0); ys[ny++][1] = -sy.a0; }
    double total = 0.0;
    for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j) total += quadrantSolidAngle(xs[i][0], xs[i][1], ys[j][0], ys[j][1], sx.d);
    return total;
}

double texelSolidAngle(Grid g, int n, int x, int y) {
    canonicalSquare(n, x, y);
    return spanSolidAngle(texelSpan(g, x, n), texelSpan(g, y, n));
}

}  // namespace octahedral

namespace detail {

double paraboloidSpanSolidAngle(TexelSpan sx, TexelSpan sy, int nodes) {
    return nodes == 40 ? diskSpan<ParaboloidDensityT<40>>(sx, sy) : diskSpan<ParaboloidDensity>(sx, sy);
}

}  // namespace detail

}  // namespace envmap
