// latlong::toFace over a row, in SIMD lanes of doubles (Highway, dispatched per CPU).
//
// The scalar function (mapping/latlong.h) is
//     u = 1/2 - atan2(x, z) / (2 pi),   v = 1/2 - atan2(y, hypot(x, z)) / pi,
// with a power-of-two rescaling for huge and denormal components and fixed answers for the
// zero and non-finite vectors. The lanes compute the same in double: hypot as sqrt(x^2 + z^2)
// (no overflow or underflow while every component is 0 or in [1e-140, 1e140]) and atan2 from Highway's
// atan on [0, 1] (a minimax polynomial, a few ulps) by the usual octant reduction
//     atan2(y, x) = s * (pi/2 - atan(|x|/|y|))   when |y| > |x|,  else s * atan(|y|/|x|),
//     then pi - a when x < 0, s = sign(y)  (so y = -0 keeps atan2's -pi on the seam).
// A group of lanes holding any other vector (zero, non-finite, out of that range) is passed
// to the scalar function whole, so the special cases have one definition.
#include "simd/rows.h"

#include "envmap/mapping/latlong.h"

#if ENVMAP_HAS_HWY
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd/latlong_row.cpp"
#include <hwy/foreach_target.h>  // re-includes this file once per target
#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>

HWY_BEFORE_NAMESPACE();
namespace envmap::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

template <class D, class V> V atan2Lanes(D d, V y, V x) {
    const V ay = hn::Abs(y), ax = hn::Abs(x);
    const auto steep = hn::Gt(ay, ax);
    // Highway's atan polynomial on [0, 1] itself: hn::Atan gives the same value there, after
    // a division it does for every lane (for arguments above 1) that this one never needs.
    const V a0 = hn::impl::AtanImpl<double>().AtanPoly(d, hn::Div(hn::Min(ax, ay), hn::Max(ax, ay)));
    const V a1 = hn::IfThenElse(steep, hn::Sub(hn::Set(d, kPi<double> / 2), a0), a0);
    const V a2 = hn::IfThenElse(hn::Lt(x, hn::Zero(d)), hn::Sub(hn::Set(d, kPi<double>), a1), a1);
    return hn::CopySign(a2, y);
}

void LocateLatLongRow(int n, const Vec3d* dirs, FaceUV<double>* where) {
    const hn::ScalableTag<double> d;
    const int lanes = int(hn::Lanes(d));
    HWY_ALIGN double us[hn::MaxLanes(d)], vs[hn::MaxLanes(d)];
    const auto lo = hn::Set(d, 1e-140), hi = hn::Set(d, 1e140), zero = hn::Zero(d);
    const auto half = hn::Set(d, 0.5), twoPi = hn::Set(d, 2 * kPi<double>), pi = hn::Set(d, kPi<double>);
    // Lanes [from, to) of the `lanes` directions at v, into w.
    const auto group = [&](const Vec3d* v, FaceUV<double>* w, int from, int to) HWY_ATTR __attribute__((always_inline)) {
        hn::Vec<decltype(d)> x, y, z;
        hn::LoadInterleaved3(d, &v[0].x, x, y, z);
        // Each component 0 or in [1e-140, 1e140] (NaN is neither): their squares neither
        // overflow nor underflow, and some component is not 0.
        const auto ordinary = [&](auto c) {
            const auto a = hn::Abs(c);
            return hn::Or(hn::Eq(a, zero), hn::And(hn::Ge(a, lo), hn::Le(a, hi)));
        };
        const auto m = hn::Max(hn::Abs(x), hn::Max(hn::Abs(y), hn::Abs(z)));
        const auto ok = hn::And(hn::And(ordinary(x), ordinary(y)), hn::And(ordinary(z), hn::Gt(m, zero)));
        if (!hn::AllTrue(d, ok)) {
            for (int j = from; j < to; ++j) w[j] = latlong::toFace(v[j]);
            return;
        }
        const auto r = hn::Sqrt(hn::MulAdd(x, x, hn::Mul(z, z)));
        const auto pole = hn::Eq(r, zero);
        const auto lat = atan2Lanes(d, y, r);
        const auto lon = hn::IfThenZeroElse(pole, atan2Lanes(d, x, z));
        hn::Store(hn::Sub(half, hn::Div(lon, twoPi)), d, us);
        hn::Store(hn::Sub(half, hn::Div(lat, pi)), d, vs);
        for (int j = from; j < to; ++j) w[j] = {0, us[j], vs[j]};
    };
    int i = 0;
    for (; i + lanes <= n; i += lanes) group(dirs + i, where + i, 0, lanes);
    // The last directions: the last whole group again, keeping the lanes not yet done; or, in
    // a row shorter than a group, the row padded with an ordinary direction.
    if (i < n && n >= lanes) {
        group(dirs + (n - lanes), where + (n - lanes), i - (n - lanes), lanes);
    } else if (i < n) {
        Vec3d pad[hn::MaxLanes(d)];
        for (int j = 0; j < lanes; ++j) pad[j] = j < n ? dirs[j] : Vec3d(0.0, 0.0, 1.0);
        group(pad, where, 0, n);
    }
}

const char* TargetHere() { return hwy::TargetName(HWY_TARGET); }

}  // namespace envmap::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace envmap::detail {
HWY_EXPORT(LocateLatLongRow);
HWY_EXPORT(TargetHere);

void locateLatLongRow(int n, const Vec3d* dirs, FaceUV<double>* where) {
    HWY_DYNAMIC_DISPATCH(LocateLatLongRow)(n, dirs, where);
}

const char* simdTarget() { return HWY_DYNAMIC_DISPATCH(TargetHere)(); }
}  // namespace envmap::detail
#endif

#else  // no Highway: the scalar function

namespace envmap::detail {
void locateLatLongRow(int n, const Vec3d* dirs, FaceUV<double>* where) {
    for (int i = 0; i < n; ++i) where[i] = latlong::toFace(dirs[i]);
}
const char* simdTarget() { return "scalar"; }
}  // namespace envmap::detail

#endif
