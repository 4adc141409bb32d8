// Reference and textbook evaluations of texel solid angles, in any precision T (float,
// double, or Quad = IEEE binary128 through GCC's __float128, 113-bit significand, for which
// sqrt, atan and sin are implemented here with argument reduction and series, because
// libquadmath is not linked). Used to measure the library's accuracy (analyze.cpp) and by the
// tests; not for production use: slow, and they cancel.
//
//   cube      four-corner sum of the antiderivative atan(s t / sqrt(1 + s^2 + t^2))
//   eac       the same at s = tan(pi a / 4)
//   lat-long  dlon (sin lat1 - sin lat0)
//   disks     Green's theorem on the boundary of texel ∩ unit disk, with a 1-form whose
//             exterior derivative is the area element:
//               sphere      2 (x dy - y dx)                  (dOmega = 4 dx dy)
//               paraboloid  2 (x dy - y dx) / (1 + x^2 + y^2) (dOmega = 4 dx dy / (1+r^2)^2)
//             Straight edges integrate in closed form, arcs of the rim to 2 dtheta and dtheta.
// In Quad the cancellation of these sums costs at most ~40 of the 113 bits at 65536 texels per
// face, which leaves a reference ~1e-22 relative: far below double's rounding.
#pragma once

#include <envmap/formats.h>
#include "envmap/envmap.h"
#include "envmap/mapping/solid_angle.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace envmap::reference {

__extension__ typedef __float128 Quad;

template <class T> struct Math {
    static T sqrt(T x) { return std::sqrt(x); }
    static T atan(T x) { return std::atan(x); }
    static T atan2(T y, T x) { return std::atan2(y, x); }
    static T sin(T x) { return std::sin(x); }
    static T tan(T x) { return std::tan(x); }
    static T pi() { return kPi<T>; }
};

template <> struct Math<Quad> {
    static Quad abs(Quad x) { return x < 0 ? -x : x; }
    static Quad pi() {
        // pi as the sum of three doubles (hi + lo + lo2 carries ~160 bits)
        return Quad(3.141592653589793116) + Quad(1.2246467991473532e-16) + Quad(-2.9947698097183397e-33);
    }
    static Quad sqrt(Quad x) {
        if (!(x > 0)) return 0;
        Quad y = std::sqrt(double(x));
        if (!(y > 0)) return 0;
        y = (y + x / y) / 2;  // Newton doubles the 53 correct bits twice
        y = (y + x / y) / 2;
        return (y + x / y) / 2;
    }
    static Quad atan(Quad x) {
        const bool neg = x < 0;
        if (neg) x = -x;
        const bool inv = x > 1;
        if (inv) x = 1 / x;
        // atan(x) = 2 atan(x / (1 + sqrt(1 + x^2))): three halvings bring |x| below tan(pi/32).
        for (int i = 0; i < 3; ++i) x = x / (1 + sqrt(1 + x * x));
        const Quad x2 = x * x;
        Quad term = x, sum = x;
        for (int k = 1; k < 40; ++k) {
            term *= -x2;
            const Quad t = term / (2 * k + 1);
            sum += t;
            if (abs(t) < Quad(1e-38) * abs(sum)) break;
        }
        Quad r = 8 * sum;
        if (inv) r = pi() / 2 - r;
        return neg ? -r : r;
    }
    static Quad atan2(Quad y, Quad x) {
        if (x > 0) return atan(y / x);
        if (x < 0) return y >= 0 ? atan(y / x) + pi() : atan(y / x) - pi();
        if (y > 0) return pi() / 2;
        if (y < 0) return -pi() / 2;
        return 0;
    }
    static Quad sin(Quad x) {
        // only used for |x| <= pi/2
        const Quad x2 = x * x;
        Quad term = x, sum = x;
        for (int k = 1; k < 60; ++k) {
            term *= -x2 / Quad((2 * k) * (2 * k + 1));
            sum += term;
            if (abs(term) < Quad(1e-38) * abs(sum)) break;
        }
        return sum;
    }
    // only used for |x| <= pi/4: cos x = sin(pi/2 - |x|)
    static Quad tan(Quad x) { return sin(x) / sin(pi() / 2 - abs(x)); }
};

template <class T> T ratio(std::int64_t a, std::int64_t d) { return T(a) / T(d); }

template <class T> T cubeFourCorner(TexelSpan sx, TexelSpan sy) {
    using M = Math<T>;
    auto F = [](T x, T y) { return M::atan(x * y / M::sqrt(x * x + y * y + T(1))); };
    const T x0 = ratio<T>(sx.a0, sx.d), x1 = ratio<T>(sx.a1, sx.d), y0 = ratio<T>(sy.a0, sy.d), y1 = ratio<T>(sy.a1, sy.d);
    return F(x1, y1) - F(x0, y1) - F(x1, y0) + F(x0, y0);
}

template <class T> T latlongSinDifference(TexelSpan su, TexelSpan sv) {
    using M = Math<T>;
    const T halfPi = M::pi() / T(2);
    const T dlon = T(2) * M::pi() * ratio<T>(su.a1 - su.a0, 2 * su.d);
    const T latTop = -halfPi * ratio<T>(sv.a0, sv.d), latBottom = -halfPi * ratio<T>(sv.a1, sv.d);
    return dlon * (M::sin(latTop) - M::sin(latBottom));
}

// Green's theorem on the boundary of (sx x sy) ∩ unit disk; `paraboloid` picks the density.
template <class T> T diskGreen(TexelSpan sx, TexelSpan sy, bool paraboloid) {
    using M = Math<T>;
    struct P2 {
        T x, y;
    };
    const std::int64_t ax[4] = {sx.a0, sx.a1, sx.a1, sx.a0}, ay[4] = {sy.a0, sy.a0, sy.a1, sy.a1};
    P2 c[4];
    bool in[4];
    for (int k = 0; k < 4; ++k) {
        c[k] = {ratio<T>(ax[k], sx.d), ratio<T>(ay[k], sx.d)};
        in[k] = ax[k] * ax[k] + ay[k] * ay[k] <= sx.d * sx.d;
    }
    struct Seg {
        P2 s, e;
    };
    std::vector<Seg> segs;
    for (int k = 0; k < 4; ++k) {
        const int n = (k + 1) % 4;
        const P2 p = c[k], q = c[n];
        const P2 d{q.x - p.x, q.y - p.y};
        if (in[k] && in[n]) {
            segs.push_back({p, q});
            continue;
        }
        const T A = d.x * d.x + d.y * d.y, B = p.x * d.x + p.y * d.y, C = p.x * p.x + p.y * p.y - T(1);
        const T disc = B * B - A * C;
        if (!(disc > 0)) continue;
        const T sq = M::sqrt(disc);
        T tin = in[k] ? T(0) : (-B - sq) / A, tout = in[n] ? T(1) : (-B + sq) / A;
        if (tin < 0) tin = 0;
        if (tout > 1) tout = 1;
        if (!(tin < tout)) continue;
        const P2 s = in[k] ? p : P2{p.x + tin * d.x, p.y + tin * d.y};
        const P2 e = in[n] ? q : P2{p.x + tout * d.x, p.y + tout * d.y};
        segs.push_back({s, e});
    }
    const T arcWeight = paraboloid ? T(1) : T(2);
    if (segs.empty()) {
        const bool originInside = sx.a0 <= 0 && sx.a1 >= 0 && sy.a0 <= 0 && sy.a1 >= 0;
        return originInside ? arcWeight * T(2) * M::pi() : T(0);
    }
    T total = 0;
    for (std::size_t i = 0; i < segs.size(); ++i) {
        const P2 s = segs[i].s, e = segs[i].e;
        const T cross = s.x * e.y - s.y * e.x;
        if (paraboloid) {
            if (cross != T(0)) {
                const P2 d{e.x - s.x, e.y - s.y};
                const T dd = d.x * d.x + d.y * d.y, sd = s.x * d.x + s.y * d.y;
                const T K = M::sqrt(dd + cross * cross);
                total += T(2) * cross / K * (M::atan((dd + sd) / K) - M::atan(sd / K));
            }
        } else {
            total += T(2) * cross;
        }
        const P2 a = e, b = segs[(i + 1) % segs.size()].s;
        if (a.x == b.x && a.y == b.y) continue;
        T dth = M::atan2(a.x * b.y - a.y * b.x, a.x * b.x + a.y * b.y);
        if (dth < 0) dth += T(2) * M::pi();
        total += arcWeight * dth;
    }
    return total;
}

// The textbook formula of each format, in precision T (one overload per format: a new
// format without one does not compile here).
template <class T> T textbook(cube::Mapping, Grid g, int size, int x, int y) {
    return cubeFourCorner<T>(texelSpan(g, x, size), texelSpan(g, y, size));
}
template <class T> T textbook(latlong::Mapping, Grid g, int size, int x, int y) {
    return latlongSinDifference<T>(texelSpan(g, x, size), texelSpan(g, y, size / 2));
}
template <class T> T textbook(sphere::Mapping, Grid g, int size, int x, int y) {
    return diskGreen<T>(texelSpan(g, x, size), texelSpan(g, y, size).mirrored(), false);
}
template <class T> T textbook(paraboloid::Mapping, Grid g, int size, int x, int y) {
    return diskGreen<T>(texelSpan(g, x, size), texelSpan(g, y, size).mirrored(), true);
}

// The equal-area map: 4 pi x the texel's area in (u, v), by definition (Clarberg 2008).
template <class T> T textbook(octahedral_equal_area::Mapping, Grid g, int size, int x, int y) {
    const TexelSpan sx = texelSpan(g, x, size), sy = texelSpan(g, y, size);
    return Math<T>::pi() * ratio<T>(sx.a1 - sx.a0, sx.d) * ratio<T>(sy.a1 - sy.a0, sy.d);
}
// The octahedral map: the texel cut by the axes and the diamond |s| + |t| = 1 into pieces
// that each lie on one octahedron face, every piece a fan of spherical triangles between its
// normalised corners (van Oosterom and Strackee with the textbook triple product), in
// precision T: independent of the library's integer clipping, and cancelling for small
// texels like the cube's four-corner sum.
template <class T> T octahedralFan(TexelSpan sx, TexelSpan sy) {
    using M = Math<T>;
    auto dir = [](T s, T t) {
        const T as = s < 0 ? -s : s, at = t < 0 ? -t : t;
        T p[3];
        if (as + at <= 1) { p[0] = as; p[1] = at; p[2] = 1 - as - at; }
        else { p[0] = 1 - at; p[1] = 1 - as; p[2] = 1 - as - at; }
        if (s < 0) p[0] = -p[0];
        if (t < 0) p[1] = -p[1];
        const T l = M::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        return std::array<T, 3>{p[0] / l, p[1] / l, p[2] / l};
    };
    auto tri = [](const std::array<T, 3>& a, const std::array<T, 3>& b, const std::array<T, 3>& c) {
        const T det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
        const T ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2], ac = a[0] * c[0] + a[1] * c[1] + a[2] * c[2],
                bc = b[0] * c[0] + b[1] * c[1] + b[2] * c[2];
        const T den = 1 + ab + ac + bc;
        return 2 * M::atan2(det < 0 ? -det : det, den);
    };
    std::vector<T> xs{ratio<T>(sx.a0, sx.d), ratio<T>(sx.a1, sx.d)}, ys{ratio<T>(sy.a0, sy.d), ratio<T>(sy.a1, sy.d)};
    if (sx.a0 < 0 && sx.a1 > 0) xs.insert(xs.begin() + 1, T(0));
    if (sy.a0 < 0 && sy.a1 > 0) ys.insert(ys.begin() + 1, T(0));
    T total = 0;
    for (std::size_t i = 0; i + 1 < xs.size(); ++i)
        for (std::size_t j = 0; j + 1 < ys.size(); ++j) {
            // One quadrant's rectangle, cut by the diamond |s| + |t| = 1 into at most two
            // convex pieces: corners with |s| + |t| on each side, and the crossings.
            const T x0 = xs[i], x1 = xs[i + 1], y0 = ys[j], y1 = ys[j + 1];
            const T cs[4][2] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
            for (int side = 0; side < 2; ++side) {
                std::vector<std::array<T, 2>> poly;
                auto level = [&](const T* c) {
                    const T l = (c[0] < 0 ? -c[0] : c[0]) + (c[1] < 0 ? -c[1] : c[1]) - 1;
                    return side == 0 ? -l : l;
                };
                for (int k = 0; k < 4; ++k) {
                    const T* p = cs[k];
                    const T* q = cs[(k + 1) % 4];
                    const T lp = level(p), lq = level(q);
                    if (lp >= 0) poly.push_back({p[0], p[1]});
                    if ((lp > 0 && lq < 0) || (lp < 0 && lq > 0)) {
                        const T f = lp / (lp - lq);
                        poly.push_back({p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1])});
                    }
                }
                for (std::size_t k = 1; k + 1 < poly.size(); ++k)
                    total += tri(dir(poly[0][0], poly[0][1]), dir(poly[k][0], poly[k][1]), dir(poly[k + 1][0], poly[k + 1][1]));
            }
        }
    return total;
}
template <class T> T textbook(octahedral::Mapping, Grid g, int size, int x, int y) {
    return octahedralFan<T>(texelSpan(g, x, size), texelSpan(g, y, size));
}

// The equi-angular cube: the cube's four-corner sum with corners at s = tan(pi a / 4).
template <class T> T textbook(eac::Mapping, Grid g, int size, int x, int y) {
    using M = Math<T>;
    auto F = [](T p, T q) { return M::atan(p * q / M::sqrt(p * p + q * q + T(1))); };
    const TexelSpan sx = texelSpan(g, x, size), sy = texelSpan(g, y, size);
    auto t = [](std::int64_t a, std::int64_t d) { return M::tan(M::pi() / T(4) * ratio<T>(a, d)); };
    const T x0 = t(sx.a0, sx.d), x1 = t(sx.a1, sx.d), y0 = t(sy.a0, sy.d), y1 = t(sy.a1, sy.d);
    return F(x1, y1) - F(x0, y1) - F(x1, y0) + F(x0, y0);
}

// Texel (x, y) of any face of a map of the given format and --size, in precision T.
template <class T> T texelSolidAngle(Format f, Grid g, int size, int x, int y) {
    return visit(f, [&](auto m) { return textbook<T>(m, g, size, x, y); });
}

}  // namespace envmap::reference
