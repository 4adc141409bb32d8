


// Bilinear lookups of a row of places, in SIMD lanes of doubles (Highway, dispatched per CPU).
//
// The arithmetic is EnvSampler::bilinear's, operation for operation, so each result is the
// same float as the scalar lookup's:
//     tx = u w - 1/2 (node grid: u (w - 1)),  x0 = floor(tx),  fx = (double) (float) (tx - x0)
//     out = (float) (((w00 a + w10 b) + w01 c) + w11 d),
//     w00 = (1 - fx)(1 - fy), w10 = fx (1 - fy), w01 = (1 - fx) fy, w11 = fx fy,
// with a, b, c, d the texels at (x0, y0), (x0 + 1, y0), (x0, y0 + 1), (x0 + 1, y0 + 1), read
// by gathers (int32 offsets: the caller keeps the map under 2^31 floats). This file is
// compiled with -ffp-contract=off, so that no product and sum is fused into one rounding the
// scalar path does not make. Only places whose four texels lie inside their face are
// looked up; the others are handed back (rest), for the border tables.
//
// With `prefetch` (a source larger than the caches), a chunk's texel rows are prefetched
// before any of its gathers: the gathers of a row of places that walks across many source
// rows then wait for memory once per chunk, not once per lookup.
#ifndef ENVMAP_SIMD_BILINEAR_ROW_SCALAR  // once, not once per target
#define ENVMAP_SIMD_BILINEAR_ROW_SCALAR
#include "simd/rows.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace envmap::detail {
namespace {

// The scalar lookup of one place (also the lanes' tail and the path without Highway).
// Returns false when the footprint leaves the face.
template <int C> inline bool bilinearOne(const BilinearSource& s, const FaceUV<double>& p, float* out) {
    const double tx = p.u * s.scaleX - s.offset, ty = p.v * s.scaleY - s.offset;
    if (!(tx >= 0 && tx < double(s.width - 1) && ty >= 0 && ty < double(s.height - 1))) return false;  // also NaN
    const int x0 = int(tx), y0 = int(ty);
    const double fx = float(tx - x0), fy = float(ty - y0);
    const double w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
    const float* a = s.data + (std::ptrdiff_t(p.face) * s.height + y0) * s.stride + std::ptrdiff_t(x0) * C;
    const float* b = a + C;
    const float* c = a + s.stride;
    const float* d = c + C;
    const auto tap = [&](const float* t, int k) { return s.repair && !std::isfinite(t[k]) ? 0.0f : t[k]; };
    for (int k = 0; k < C; ++k) out[k] = float(w00 * tap(a, k) + w10 * tap(b, k) + w01 * tap(c, k) + w11 * tap(d, k));
    return true;
}

template <int C>
int bilinearRowScalar(const BilinearSource& s, int begin, int n, const FaceUV<double>* where, float* out, int* rest,
                      int restCount) {
    for (int i = begin; i < n; ++i)
        if (!bilinearOne<C>(s, where[i], out + std::ptrdiff_t(i) * C)) rest[restCount++] = i;
    return restCount;
}

}  // namespace
}  // namespace envmap::detail
#endif

#if ENVMAP_HAS_HWY
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd/bilinear_row.cpp"
#include <hwy/foreach_target.h>  // re-includes this file once per target
#include <hwy/highway.h>
#endif

#if ENVMAP_HAS_HWY
HWY_BEFORE_NAMESPACE();
namespace envmap::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

static_assert(sizeof(FaceUV<double>) == 24 && offsetof(FaceUV<double>, u) == 8 && offsetof(FaceUV<double>, v) == 16 &&
              sizeof(int) == 4 && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__);
constexpr int kChunk = 256;  // places whose texel rows are prefetched together

template <int C>
int BilinearRowC(const BilinearSource& s, int n, const FaceUV<double>* where, float* out, int* rest) {
    const hn::ScalableTag<double> d;
    const hn::Rebind<float, decltype(d)> df;
    const hn::Rebind<std::int32_t, decltype(d)> di;
    const int lanes = int(hn::Lanes(d));
    const hn::RebindToUnsigned<decltype(d)> du;
    const auto lowWord = hn::Set(du, 0xffffffffull);
    HWY_ALIGN float res[C][hn::MaxLanes(d)];
    HWY_ALIGN double ok[hn::MaxLanes(d)];
    const auto scaleX = hn::Set(d, s.scaleX), scaleY = hn::Set(d, s.scaleY), offset = hn::Set(d, s.offset);
    const auto height = hn::Set(d, double(s.height));
    const auto xEnd = hn::Set(d, double(s.width - 1)), yEnd = hn::Set(d, double(s.height - 1));
    const auto one = hn::Set(d, 1.0), zero = hn::Zero(d);
    const auto stride = hn::Set(d, double(s.stride)), channels = hn::Set(d, double(C));
    const float* base = s.data;
    const float* below = s.data + s.stride;
    int restCount = 0;
    // Lanes [from, to) of the `lanes` places at w (place `first` + j of the row): their values
    // go to out, the ones whose footprint leaves the face to rest.
    const auto group = [&](const FaceUV<double>* w, int first, int from, int to) HWY_ATTR __attribute__((always_inline)) {
        float* o = out + std::ptrdiff_t(first) * C;
        // A FaceUV<double> is three 8-byte words: the face (an int and 4 bytes of padding), u, v.
        hn::Vec<decltype(d)> faceWord, u, v;
        hn::LoadInterleaved3(d, reinterpret_cast<const double*>(w), faceWord, u, v);
        const auto face = hn::ConvertTo(d, hn::And(hn::BitCast(du, faceWord), lowWord));
        const auto tx = hn::Sub(hn::Mul(u, scaleX), offset);
        const auto ty = hn::Sub(hn::Mul(v, scaleY), offset);
        const auto inside = hn::And(hn::And(hn::Ge(tx, zero), hn::Lt(tx, xEnd)), hn::And(hn::Ge(ty, zero), hn::Lt(ty, yEnd)));
        if (hn::AllFalse(d, inside)) {
            for (int j = from; j < to; ++j) rest[restCount++] = first + j;
            return;
        }
        // Lanes outside read texel 0 (their results are not kept).
        const auto x0 = hn::IfThenElseZero(inside, hn::Floor(tx)), y0 = hn::IfThenElseZero(inside, hn::Floor(ty));
        const auto fx = hn::PromoteTo(d, hn::DemoteTo(df, hn::IfThenElseZero(inside, hn::Sub(tx, x0))));
        const auto fy = hn::PromoteTo(d, hn::DemoteTo(df, hn::IfThenElseZero(inside, hn::Sub(ty, y0))));
        const auto gx = hn::Sub(one, fx), gy = hn::Sub(one, fy);
        const auto w00 = hn::Mul(gx, gy), w10 = hn::Mul(fx, gy), w01 = hn::Mul(gx, fy), w11 = hn::Mul(fx, fy);
        // Exact integers below 2^31 in double, then the int32 offsets of the gathers.
        const auto row = hn::Add(hn::Mul(hn::IfThenElseZero(inside, face), height), y0);
        const auto at = hn::DemoteTo(di, hn::Add(hn::Mul(row, stride), hn::Mul(x0, channels)));
        auto finite = hn::Eq(one, one);
        for (int k = 0; k < C; ++k) {
            auto ta = hn::GatherIndex(df, base + k, at), tb = hn::GatherIndex(df, base + C + k, at);
            auto tc = hn::GatherIndex(df, below + k, at), td = hn::GatherIndex(df, below + C + k, at);
            if (s.repair) {
                ta = hn::IfThenElseZero(hn::IsFinite(ta), ta);
                tb = hn::IfThenElseZero(hn::IsFinite(tb), tb);
                tc = hn::IfThenElseZero(hn::IsFinite(tc), tc);
                td = hn::IfThenElseZero(hn::IsFinite(td), td);
            }
            auto sum = hn::Mul(w00, hn::PromoteTo(d, ta));
            sum = hn::Add(sum, hn::Mul(w10, hn::PromoteTo(d, tb)));
            sum = hn::Add(sum, hn::Mul(w01, hn::PromoteTo(d, tc)));
            sum = hn::Add(sum, hn::Mul(w11, hn::PromoteTo(d, td)));
            finite = hn::And(finite, hn::IsFinite(sum));
            hn::Store(hn::DemoteTo(df, sum), df, res[k]);
        }
        if (!hn::AllTrue(d, finite)) {  // Inf and NaN: the scalar rounding (some targets' DemoteTo clamps)
            for (int j = from; j < to; ++j)
                if (!bilinearOne<C>(s, w[j], o + j * C)) rest[restCount++] = first + j;
            return;
        }
        if (from == 0 && to == lanes && hn::AllTrue(d, inside)) {
            if constexpr (C == 3) {
                hn::StoreInterleaved3(hn::Load(df, res[0]), hn::Load(df, res[1]), hn::Load(df, res[2]), df, o);
            } else if constexpr (C == 4) {
                hn::StoreInterleaved4(hn::Load(df, res[0]), hn::Load(df, res[1]), hn::Load(df, res[2]),
                                      hn::Load(df, res[3]), df, o);
            } else {
                hn::StoreU(hn::Load(df, res[0]), df, o);
            }
            return;
        }
        hn::Store(hn::VecFromMask(d, inside), d, ok);
        for (int j = from; j < to; ++j) {
            if (ok[j] == 0.0) {
                rest[restCount++] = first + j;
                continue;
            }
            for (int k = 0; k < C; ++k) o[j * C + k] = res[k][j];
        }
    };
    int i = 0;
    for (int chunk = 0; chunk < n; chunk += kChunk) {
        const int chunkEnd = std::min(n, chunk + kChunk);
        for (int j = chunk; j < (s.prefetch ? chunkEnd : chunk); ++j) {  // each footprint's rows, into the cache
            const FaceUV<double>& p = where[j];
            const double tx = p.u * s.scaleX - s.offset, ty = p.v * s.scaleY - s.offset;
            if (!(tx >= 0 && tx < double(s.width - 1) && ty >= 0 && ty < double(s.height - 1))) continue;
            const float* a = s.data + (std::ptrdiff_t(p.face) * s.height + int(ty)) * s.stride + std::ptrdiff_t(int(tx)) * C;
            __builtin_prefetch(a);
            __builtin_prefetch(a + s.stride);
        }
        for (; i + lanes <= chunkEnd; i += lanes) group(where + i, i, 0, lanes);
    }
    // The last places: the last whole group again, keeping the lanes not yet done; or, in a row
    // shorter than a group, the row padded with its first place.
    if (i < n && n >= lanes) {
        group(where + (n - lanes), n - lanes, i - (n - lanes), lanes);
    } else if (i < n) {
        FaceUV<double> pad[hn::MaxLanes(d)];
        for (int j = 0; j < lanes; ++j) pad[j] = where[j < n ? j : 0];
        group(pad, 0, 0, n);
    }
    return restCount;
}

int BilinearRow(const BilinearSource& s, int n, const FaceUV<double>* where, float* out, int* rest) {
    switch (s.channels) {
        case 1: return BilinearRowC<1>(s, n, where, out, rest);
        case 3: return BilinearRowC<3>(s, n, where, out, rest);
        default: return BilinearRowC<4>(s, n, where, out, rest);
    }
}

}  // namespace envmap::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace envmap::detail {
HWY_EXPORT(BilinearRow);

int bilinearRow(const BilinearSource& s, int n, const FaceUV<double>* where, float* out, int* rest) {
    return HWY_DYNAMIC_DISPATCH(BilinearRow)(s, n, where, out, rest);
}
}  // namespace envmap::detail
#endif

#else  // no Highway: the scalar lookups

namespace envmap::detail {
int bilinearRow(const BilinearSource& s, int n, const FaceUV<double>* where, float* out, int* rest) {
    switch (s.channels) {
        case 1: return bilinearRowScalar<1>(s, 0, n, where, out, rest, 0);
        case 3: return bilinearRowScalar<3>(s, 0, n, where, out, rest, 0);
        default: return bilinearRowScalar<4>(s, 0, n, where, out, rest, 0);
    }
}
}  // namespace envmap::detail

#endif
