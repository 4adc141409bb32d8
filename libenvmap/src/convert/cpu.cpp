// Point filters on the CPU (nearest, bilinear, bicubic): each output texel centre's
// direction, rotated, looked up in the source through EnvSampler.
//
// Per output row, the directions of the whole row are computed first (the output format's
// RowsOf: per-row and per-column terms once), then located in the source, then looked up
// with the source rows prefetched a few texels ahead, so that lookups into a source larger
// than the cache wait for memory less (bench/results/throughput.md, scaling checks).
#include "envmap/formats.h"
#include "kernels.h"

#include <algorithm>
#include <vector>

namespace envmap::detail {

namespace {

constexpr int kPrefetchAhead = 8;  // texels between a prefetch and its lookup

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
            rowDirections.directions(face, v, dirs.data());
            if (job.rotate)
                for (Vec3d& d : dirs) d = job.toSource * d;
            for (int x = 0; x < fw; ++x) where[x] = job.sampler.locate(dirs[x]);
            for (int x = 0; x < std::min(fw, kPrefetchAhead); ++x) job.sampler.prefetch(where[x]);
            for (int x = 0; x < fw; ++x, out += channels) {
                if (x + kPrefetchAhead < fw) job.sampler.prefetch(where[x + kPrefetchAhead]);
                if (zeroOutside && !M::inDomain(colU[std::size_t(x)], v)) {
                    std::fill_n(out, channels, 0.0f);
                    continue;
                }
                job.sampler.sample(dirs[x], where[x], out);
            }
        }
    };
}

}  // namespace

RowRange pointKernel(const ConvertJob& job) {
    return visit(job.options.to, [&](auto m) { return pointRows<decltype(m)>(job); });
}

}  // namespace envmap::detail
