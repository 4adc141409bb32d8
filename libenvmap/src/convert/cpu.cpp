// Point filters on the CPU (nearest, bilinear, bicubic): each output texel centre's
// direction, rotated, looked up in the source through EnvSampler.
//
// Per output row: the directions of the whole row first (the output format's RowsOf: per-row
// and per-column terms once), then their places in the source (EnvSampler::locateRow: SIMD
// lanes for a lat-long source), then the lookups (EnvSampler::sampleRow: interior bilinear
// footprints read directly, source rows prefetched ahead). A disk output with
// Outside::Zero looks up only the row's span inside the disk (a disk meets a row in one
// interval) and zeroes the rest.
#include "envmap/formats.h"
#include "kernels.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace envmap::detail {

namespace {


template <class M> RowRange pointRows(const ConvertJob& job) {
    // The columns' u and their per-column terms, once per conversion.
    const int width = job.dst.faceWidth();
    std::vector<double> colU(static_cast<std::size_t>(width));
    for (int x = 0; x < width; ++x) colU[std::size_t(x)] = gridCentre<double>(job.options.grid, x, width);
    RowsOf<M> rowDirections(colU.data(), width);
    return [&job, colU = std::move(colU), rowDirections = std::move(rowDirections)](std::int64_t begin, std::int64_t end) {
        const ConvertOptions& o = job.options;
        EnvMap& dst = job.dst;
        const int fw = dst.faceWidth(), fh = dst.faceHeight(), channels = dst.channels();
        const bool zeroOutside = M::disk && o.outside == Outside::Zero;
        std::vector<Vec3d> dirs(static_cast<std::size_t>(fw));
        std::vector<FaceUV<double>> where(static_cast<std::size_t>(fw));
        for (std::int64_t r = begin; r < end; ++r) {
            const int face = int(r / fh), y = int(r % fh);
            float* out = dst.face(face).row(y);
            const double v = gridCentre<double>(o.grid, y, fh);
            int first = 0, last = fw;  // the columns looked up: [first, last)
            if (zeroOutside) {
                while (first < fw && !M::inDomain(colU[std::size_t(first)], v)) ++first;
                while (last > first && !M::inDomain(colU[std::size_t(last - 1)], v)) --last;
                std::fill(out, out + std::ptrdiff_t(first) * channels, 0.0f);
                std::fill(out + std::ptrdiff_t(last) * channels, out + std::ptrdiff_t(fw) * channels, 0.0f);
                if (first == last) continue;
            }
            rowDirections.directions(face, v, dirs.data());
            if (job.rotate)
                for (int x = first; x < last; ++x) dirs[std::size_t(x)] = job.toSource * dirs[std::size_t(x)];
            job.sampler.locateRow(last - first, dirs.data() + first, where.data() + first);
            job.sampler.sampleRow(last - first, dirs.data() + first, where.data() + first, out + std::ptrdiff_t(first) * channels);
        }
    };
}

template <class M> RowRange copyRows(const ConvertJob& job, RowRange outside) {
    return [&job, outside = std::move(outside)](std::int64_t begin, std::int64_t end) {
        const EnvMap& src = job.source;
        EnvMap& dst = job.dst;
        const Grid grid = job.options.grid;
        const bool repair = job.options.nan == NanPolicy::Repair;
        const int fw = dst.faceWidth(), fh = dst.faceHeight(), channels = dst.channels();
        for (std::int64_t r = begin; r < end; ++r) {
            const int face = int(r / fh), y = int(r % fh);
            const float* in = src.face(face).row(y);
            float* out = dst.face(face).row(y);
            const double v = gridCentre<double>(grid, y, fh);
            bool whole = true;
            if constexpr (M::disk) {
                for (int x = 0; x < fw && whole; ++x) whole = M::inDomain(gridCentre<double>(grid, x, fw), v);
                if (!whole) outside(r, r + 1);
            }
            for (int x = 0; x < fw; ++x) {
                if (!whole && !M::inDomain(gridCentre<double>(grid, x, fw), v)) continue;
                for (int c = 0; c < channels; ++c) {
                    const float value = in[std::ptrdiff_t(x) * channels + c];
                    out[std::ptrdiff_t(x) * channels + c] = repair && !std::isfinite(value) ? 0.0f : value;
                }
            }
        }
    };
}

}  // namespace

RowRange copyKernel(const ConvertJob& job, RowRange outside) {
    return visit(job.options.to, [&](auto m) { return copyRows<decltype(m)>(job, std::move(outside)); });
}

RowRange pointKernel(const ConvertJob& job) {
    return visit(job.options.to, [&](auto m) { return pointRows<decltype(m)>(job); });
}

}  // namespace envmap::detail
