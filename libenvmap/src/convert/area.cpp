// The area filter on the CPU: each output texel is the solid-angle-weighted mean of the
// source's bilinear reconstruction over the texel's footprint on the sphere.
//
// The footprint is integrated with a k x k midpoint rule in the output texel's (u, v).
// k follows how many source texels the footprint spans along its longest side: sub-samples
// are at most 1/kOversample of the source's smallest texel extent apart,
//     k = ceil(kOversample * (source texels per radian, densest direction)
//                          / (output texels per radian, sparsest direction)),
// with the source density taken at the footprint's centre and corners, up to kMaxArea.
// Weights are the output mapping's dOmega/(du dv) at each sub-sample (the rule's error is
// O(1/k^2)); normalising by their sum keeps a constant map constant to rounding. Texels that
// a disk's rim cuts get at least AREA_RIM_MIN^2 sub-samples, and only the inside ones count.
// shaders/convert.frag mirrors this on the GPU with the same k, sub-samples and weights.
#include "envmap/formats.h"
#include "kernels.h"
#include "shared_constants.h"

#include <algorithm>
#include <cmath>

namespace envmap::detail {

namespace {

constexpr int kMaxArea = shared::AREA_MAX;              // at most 32 x 32 sub-samples per output texel
constexpr double kOversample = shared::AREA_OVERSAMPLE;  // sub-samples per source texel, per axis

// Sub-samples per axis for output texel [bu] x [bv] of format M read from source format S.
template <class M, class S>
int subSamples(const ConvertJob& job, int face, Vec2d bu, Vec2d bv, double uc, double vc) {
    const int fw = job.dst.faceWidth(), fh = job.dst.faceHeight();
    const int sw = job.source.faceWidth(), sh = job.source.faceHeight();
    double srcDensity = 0;
    const double pu[5] = {uc, bu.x, bu.y, bu.x, bu.y}, pv[5] = {vc, bv.x, bv.x, bv.y, bv.y};
    for (int i = 0; i < 5; ++i) {
        const FaceUV<double> sp = S::toFace(job.sourceDirection(M::toDirection(face, pu[i], pv[i])));
        srcDensity = std::max(srcDensity, S::texelDensity(sw, sh, sp.u, sp.v).maxPerRad);
    }
    const double outDensity = M::texelDensity(fw, fh, uc, vc).minPerRad;
    // Clamped before the conversion to int: the ratio reaches ~1e13 at a lat-long pole or
    // the sphere map's rim, where int(ratio) would be undefined behaviour.
    int k = int(std::clamp(std::ceil(kOversample * srcDensity / outDensity), 1.0, double(kMaxArea)));
    if constexpr (M::disk) {  // a texel the rim cuts is integrated over its inside part only
        const bool c0 = M::inDomain(bu.x, bv.x), c1 = M::inDomain(bu.y, bv.x), c2 = M::inDomain(bu.x, bv.y),
                   c3 = M::inDomain(bu.y, bv.y);
        if (!(c0 && c1 && c2 && c3) && (c0 || c1 || c2 || c3 || M::inDomain(uc, vc))) k = std::max(k, shared::AREA_RIM_MIN);
    }
    return k;
}

// Weighted sum over the k x k sub-samples at su[i] x sv[j]; returns the total weight.
// `rows` is the worker's scratch for formats with RowsOf.
template <class M>
double integrate(const ConvertJob& job, int face, int k, const double* su, const double* sv, RowsOf<M>& rows,
                 double* acc) {
    const int channels = job.dst.channels();
    double total = 0;
    float val[4];
    auto add = [&](const Vec3d& d, double wt) {
        job.sampler.sample(job.sourceDirection(d), val);
        for (int c = 0; c < channels; ++c) acc[c] += wt * val[c];
        total += wt;
    };
    if constexpr (requires { typename M::Rows; }) {
        // Separable formats (lat-long): the trigonometry of each column and row once (2k, not
        // 2k^2), and a weight that depends on the row alone (its constant factor cancels in
        // the normalisation).
        rows.assign(su, k);
        Vec3d dirs[kMaxArea];
        for (int j = 0; j < k; ++j) {
            const double wt = M::Rows::rowWeight(sv[j]);
            if (wt <= 0) continue;
            rows.directions(face, sv[j], dirs);
            for (int i = 0; i < k; ++i) add(dirs[i], wt);
        }
    } else {
        for (int j = 0; j < k; ++j)
            for (int i = 0; i < k; ++i) {
                const double wt = M::solidAngleDensity(su[i], sv[j]);
                if (wt > 0) add(M::toDirection(face, su[i], sv[j]), wt);
            }
    }
    return total;
}

template <class M, class S>
void areaTexel(const ConvertJob& job, int face, int x, int y, RowsOf<M>& rows, float* out) {
    const ConvertOptions& o = job.options;
    const int fw = job.dst.faceWidth(), fh = job.dst.faceHeight(), channels = job.dst.channels();
    const Vec2d bu = gridTexelBounds<double>(o.grid, x, fw), bv = gridTexelBounds<double>(o.grid, y, fh);
    const double uc = gridCentre<double>(o.grid, x, fw), vc = gridCentre<double>(o.grid, y, fh);
    const int k = subSamples<M, S>(job, face, bu, bv, uc, vc);
    double su[kMaxArea], sv[kMaxArea];
    for (int i = 0; i < k; ++i) {
        su[i] = bu.x + (i + 0.5) / k * (bu.y - bu.x);
        sv[i] = bv.x + (i + 0.5) / k * (bv.y - bv.x);
    }
    double acc[4] = {0, 0, 0, 0};
    const double total = integrate<M>(job, face, k, su, sv, rows, acc);
    if (total > 0) {
        for (int c = 0; c < channels; ++c) out[c] = float(acc[c] / total);
        return;
    }
    // Wholly outside a disk: the outside policy (Extend: the continuation's value).
    if (o.outside == Outside::Zero) {
        std::fill_n(out, channels, 0.0f);
        return;
    }
    job.sampler.sample(job.sourceDirection(M::toDirection(face, uc, vc)), out);
}

template <class M, class S> RowRange areaRows(const ConvertJob& job) {
    return [&job](std::int64_t begin, std::int64_t end) {
        EnvMap& dst = job.dst;
        const int fw = dst.faceWidth(), fh = dst.faceHeight(), channels = dst.channels();
        RowsOf<M> rows;
        for (std::int64_t r = begin; r < end; ++r) {
            const int face = int(r / fh), y = int(r % fh);
            float* out = dst.face(face).row(y);
            for (int x = 0; x < fw; ++x, out += channels) areaTexel<M, S>(job, face, x, y, rows, out);
        }
    };
}

}  // namespace

RowRange areaKernel(const ConvertJob& job) {
    return visit(job.options.to, [&](auto m) {
        return visit(job.source.format(), [&](auto s) { return areaRows<decltype(m), decltype(s)>(job); });
    });
}

}  // namespace envmap::detail
