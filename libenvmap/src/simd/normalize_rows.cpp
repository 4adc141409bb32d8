// glm::normalize over a row of vectors, in SIMD lanes of doubles (Highway, dispatched per CPU):
//     v * (1 / sqrt((x x + y y) + z z)),
// glm's operations in glm's order, each correctly rounded (this folder is compiled without
// fused multiply-adds), so the vectors are the scalar function's to the bit.
#include "envmap/mapping/common.h"

#if ENVMAP_HAS_HWY
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "simd/normalize_rows.cpp"
#include <hwy/foreach_target.h>  // re-includes this file once per target
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace envmap::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void NormalizeRows(int n, Vec3d* v) {
    const hn::ScalableTag<double> d;
    const int lanes = int(hn::Lanes(d));
    const auto one = hn::Set(d, 1.0);
    int i = 0;
    for (; i + lanes <= n; i += lanes) {
        hn::Vec<decltype(d)> x, y, z;
        hn::LoadInterleaved3(d, &v[i].x, x, y, z);
        const auto s = hn::Div(one, hn::Sqrt(hn::Add(hn::Add(hn::Mul(x, x), hn::Mul(y, y)), hn::Mul(z, z))));
        hn::StoreInterleaved3(hn::Mul(x, s), hn::Mul(y, s), hn::Mul(z, s), d, &v[i].x);
    }
    for (; i < n; ++i) v[i] = glm::normalize(v[i]);
}

}  // namespace envmap::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace envmap {
namespace detail {
HWY_EXPORT(NormalizeRows);
}
void normalizeRows(int n, Vec3d* v) { HWY_DYNAMIC_DISPATCH(detail::NormalizeRows)(n, v); }
}  // namespace envmap
#endif

#else  // no Highway: glm::normalize

namespace envmap {
void normalizeRows(int n, Vec3d* v) {
    for (int i = 0; i < n; ++i) v[i] = glm::normalize(v[i]);
}
}  // namespace envmap

#endif
