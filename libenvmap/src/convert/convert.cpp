// CPU conversion (envmap/convert.h): options, the NaN policy, the sampler, then the kernel of
// the chosen filter (kernels.h).
#include "envmap/convert.h"

#include "envmap/convention.h"

#include "envmap/error.h"
#include "envmap/formats.h"
#include "envmap/parallel.h"
#include "kernels.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>

namespace envmap {

int defaultSize(Format from, int fromSize, Format to) {
    // Cube-equivalent face size: texels per unit of tan at the centre of a face.
    const double e = visit(from, [&](auto m) { return decltype(m)::cubeEquivalent(fromSize); });
    return visit(to, [&](auto m) { return decltype(m)::sizeForCubeEquivalent(e); });
}

std::int64_t countNonFinite(const Image& img) {
    std::int64_t n = 0;
    for (float v : img.pixels()) n += !std::isfinite(v);
    return n;
}

Mat3d rotationFromYawPitchRoll(double yawDeg, double pitchDeg, double rollDeg) {
    const double k = kPi<double> / 180.0;
    const double cy = std::cos(yawDeg * k), sy = std::sin(yawDeg * k);
    const double cp = std::cos(pitchDeg * k), sp = std::sin(pitchDeg * k);
    const double cr = std::cos(rollDeg * k), sr = std::sin(rollDeg * k);
    // glm matrices are column-major: Mat3d(col0, col1, col2).
    const Mat3d ry(Vec3d(cy, 0, -sy), Vec3d(0, 1, 0), Vec3d(sy, 0, cy));
    const Mat3d rx(Vec3d(1, 0, 0), Vec3d(0, cp, sp), Vec3d(0, -sp, cp));
    const Mat3d rz(Vec3d(cr, sr, 0), Vec3d(-sr, cr, 0), Vec3d(0, 0, 1));
    return ry * rx * rz;
}

namespace {

// Whether the relabelling `m` moves every texel centre (in its domain) of `map` onto a texel
// centre of the same format, size and grid: then the nearest filter is a texel permutation.
bool permutesTexels(const EnvMap& map, const Mat3d& m) {
    const int w = map.faceWidth(), h = map.faceHeight();
    for (int f = 0; f < map.faceCount(); ++f)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                if (!map.texelInDomain(f, x, y)) continue;
                const Vec3d d = m * faceToDirection(map.format(), f, gridCentre<double>(map.grid(), x, w),
                                                    gridCentre<double>(map.grid(), y, h));
                const FaceUV<double> t = directionToFace(map.format(), d);
                const double tx = gridToTexel(map.grid(), t.u, w), ty = gridToTexel(map.grid(), t.v, h);
                if (std::abs(tx - std::round(tx)) > 1e-6 || std::abs(ty - std::round(ty)) > 1e-6) return false;
            }
    return true;
}

}  // namespace

EnvMap inConvention(const EnvMap& map, Convention to, int threads) {
    ConvertOptions o;
    o.to = map.format();
    o.size = map.size();
    o.grid = map.grid();
    o.convention = to;
    o.threads = threads;
    // A permutation moves the texels as they are (bilinear at a texel centre is the texel only
    // to rounding, and blends at a disk's rim); another unfolding is resampled.
    const Mat3d m = conventionRotation(map.convention(), map.format(), to, map.format());
    o.filter = permutesTexels(map, glm::transpose(m)) ? Filter::Nearest : Filter::Bilinear;
    EnvMap r = convert(map, o);
    r.setLayout(map.layout());
    return r;
}

EnvMap convert(const EnvMap& src, const ConvertOptions& o, ConvertStats* stats) {
    return detail::convertArea(src, o, true, stats);
}

EnvMap detail::convertArea(const EnvMap& src, const ConvertOptions& options, bool remap, ConvertStats* stats) {
    const auto t0 = std::chrono::steady_clock::now();
    if (src.empty()) throw Error(Error::Kind::Usage, "convert: the source map is empty");
    // The conventions of the source and the output fold into the rotation (convention.h).
    ConvertOptions o = options;
    o.rotation = conventionRotation(src.convention(), src.format(), o.convention, o.to, o.rotation);
    const int size = o.size > 0 ? o.size : defaultSize(src.format(), src.size(), o.to);
    EnvMap dst(o.to, size, src.channels(), o.grid);
    dst.setConvention(o.convention);

    // NaN/Inf policy, the same for every filter: Repair reads non-finite texels as 0 tap by
    // tap (no pass over the source, so the cost stays independent of its size); Error needs
    // the count first.
    std::int64_t bad = -1;
    if (o.nan == NanPolicy::Error) {
        bad = countNonFinite(src.storage());
        if (bad > 0)
            throw Error(Error::Kind::Numeric, "convert: the source has " + std::to_string(bad) +
                                                  " NaN/Inf values (use --nan repair or keep)");
    }
    const EnvSampler sampler(src, o.filter == Filter::Area ? Filter::Bilinear : o.filter, o.nan == NanPolicy::Repair);
    const detail::ConvertJob job{src, sampler, dst, o, glm::transpose(o.rotation), o.rotation != Mat3d(1.0)};

    // The source's own format, size and grid, unrotated: each output texel is a source texel.
    const bool copy = src.format() == o.to && src.size() == size && src.grid() == o.grid && o.rotation == Mat3d(1.0);
    // Only a disk format's texels outside its disk are resampled then.
    const bool resample = !copy || visit(o.to, [](auto m) { return decltype(m)::disk; });
    detail::RowRange kernel;
    if (resample) kernel = o.filter == Filter::Area ? detail::areaKernel(job, remap) : detail::pointKernel(job);
    if (copy) kernel = detail::copyKernel(job, std::move(kernel));
    const std::int64_t rows = std::int64_t(dst.faceHeight()) * dst.faceCount();
    std::atomic<std::int64_t> done{0};
    std::atomic<bool> cancelled{false};
    // Progress from whichever worker finishes a chunk, one call at a time and never going back
    // (a worker that finds the callback busy skips its report); the first `false` cancels.
    std::mutex reporting;
    std::int64_t reported = 0;
    parallelFor(
        rows, o.threads,
        [&](std::int64_t begin, std::int64_t end, int) {
            kernel(begin, end);
            const std::int64_t total = done.fetch_add(end - begin) + (end - begin);
            if (!o.progress) return;
            std::unique_lock<std::mutex> lock(reporting, std::try_to_lock);
            if (!lock.owns_lock() || cancelled || total <= reported) return;
            reported = total;
            if (!o.progress(double(total) / double(rows))) cancelled = true;
        },
        0, [&] { return cancelled.load(); });
    if (cancelled) throw Error(Error::Kind::Output, "convert: cancelled");
    if (o.progress) o.progress(1.0);

    if (o.outside == Outside::Alpha) dst = withCoverageAlpha(dst);
    if (stats) {
        stats->nonFiniteSource = bad;
        stats->copied = copy;
        stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return dst;
}

}  // namespace envmap
