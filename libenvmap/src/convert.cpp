#include "envmap/convert.h"

#include "envmap/error.h"
#include "envmap/mapping/cube.h"
#include "envmap/mapping/latlong.h"
#include "envmap/mapping/paraboloid.h"
#include "envmap/mapping/sphere.h"
#include "jacobian.h"
#include "envmap/parallel.h"
#include "envmap/sampler.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <vector>

namespace envmap {

int defaultSize(Format from, int fromSize, Format to) {
    // Cube-equivalent face size: texels per unit of tan at the centre of a face.
    double e = fromSize;
    if (from == Format::LatLong) e = fromSize / 4.0;
    else if (from == Format::Sphere || from == Format::Paraboloid) e = fromSize / 2.0;
    switch (to) {
        case Format::Cube: return std::max(1, int(std::lround(e)));
        case Format::LatLong: return std::max(2, 2 * int(std::lround(2 * e)));
        default: return std::max(1, int(std::lround(2 * e)));
    }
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


bool isIdentity(const Mat3d& m) { return m == Mat3d(1.0); }

constexpr int kPrefetchAhead = 8;   // point filters: texels between a prefetch and its lookup
constexpr int kMaxArea = 32;        // at most 32 x 32 sub-samples per output texel
constexpr double kOversample = 2.0;  // area filter: sub-samples per source texel, per axis

}  // namespace

EnvMap convert(const EnvMap& src, const ConvertOptions& o, ConvertStats* stats) {
    const auto t0 = std::chrono::steady_clock::now();
    if (src.empty()) throw Error(Error::Kind::Usage, "convert: the source map is empty");
    const int size = o.size > 0 ? o.size : defaultSize(src.format(), src.size(), o.to);
    EnvMap dst(o.to, size, src.channels(), o.grid);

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
    const EnvMap& source = src;
    // The area filter integrates the bilinear reconstruction over each output footprint.
    const EnvSampler sampler(source, o.filter == Filter::Area ? Filter::Bilinear : o.filter,
                             o.nan == NanPolicy::Repair);

    const int fw = dst.faceWidth(), fh = dst.faceHeight(), channels = dst.channels();
    const bool disk = o.to == Format::Sphere || o.to == Format::Paraboloid;
    const bool rotate = !isIdentity(o.rotation);
    const Mat3d inv = glm::transpose(o.rotation);
    const std::int64_t rows = std::int64_t(fh) * dst.faceCount();
    std::atomic<std::int64_t> done{0};
    std::atomic<bool> cancelled{false};

    // One output texel with the area filter: the solid-angle-weighted mean over a k x k
    // midpoint subdivision of its footprint. k follows how many source texels the footprint
    // spans along its longest side: sub-samples are at most 1/kOversample of the source's
    // smallest texel extent apart, k = ceil(kOversample * (source texels per radian along its
    // densest direction) / (output texels per radian along its sparsest)), with the source
    // density taken at the footprint's centre and corners, up to kMaxArea. Weights are
    // dOmega/(du dv) at each sub-sample (the midpoint rule's error is O(1/k^2)); normalising by
    // their sum keeps a constant map constant to rounding.
    const int sw = source.faceWidth(), sh = source.faceHeight();
    auto areaTexel = [&](int face, int x, int y, float* out) {
        const Vec2d bu = gridTexelBounds<double>(o.grid, x, fw), bv = gridTexelBounds<double>(o.grid, y, fh);
        const double uc = gridCentre<double>(o.grid, x, fw), vc = gridCentre<double>(o.grid, y, fh);
        double srcDensity = 0;
        const double pu[5] = {uc, bu.x, bu.y, bu.x, bu.y}, pv[5] = {vc, bv.x, bv.x, bv.y, bv.y};
        for (int i = 0; i < 5; ++i) {
            Vec3d d = faceToDirection(o.to, face, pu[i], pv[i]);
            if (rotate) d = inv * d;
            const FaceUV<double> sp = directionToFace(source.format(), d);
            srcDensity = std::max(srcDensity, detail::texelDensity(source.format(), sw, sh, sp.u, sp.v).maxPerRad);
        }
        const double outDensity = detail::texelDensity(o.to, fw, fh, uc, vc).minPerRad;
        // Clamped before the conversion to int: the ratio reaches ~1e13 at a lat-long pole or
        // the sphere map's rim, where int(ratio) would be undefined behaviour.
        int k = int(std::clamp(std::ceil(kOversample * srcDensity / outDensity), 1.0, double(kMaxArea)));
        if (disk) {  // a texel the rim cuts is integrated over its inside part only
            const bool c0 = uvInDomain(o.to, bu.x, bv.x), c1 = uvInDomain(o.to, bu.y, bv.x),
                       c2 = uvInDomain(o.to, bu.x, bv.y), c3 = uvInDomain(o.to, bu.y, bv.y);
            if (!(c0 && c1 && c2 && c3) && (c0 || c1 || c2 || c3 || uvInDomain(o.to, uc, vc))) k = std::max(k, 8);
        }
        double acc[4] = {0, 0, 0, 0}, total = 0;
        float val[4];
        // The sub-sample grid is a product of k columns and k rows: for a lat-long output the
        // trigonometry of each column and row is computed once (2k sincos, not 2k^2), and its
        // weight dOmega/(du dv) = 2 pi^2 cos(lat) depends on the row alone (the constant
        // factor cancels in the normalisation).
        double su[kMaxArea], sv[kMaxArea];
        for (int i = 0; i < k; ++i) {
            su[i] = bu.x + (i + 0.5) / k * (bu.y - bu.x);
            sv[i] = bv.x + (i + 0.5) / k * (bv.y - bv.x);
        }
        if (o.to == Format::LatLong) {
            double sinLon[kMaxArea], cosLon[kMaxArea];
            for (int i = 0; i < k; ++i) {
                const double lon = 2 * kPi<double> * (0.5 - su[i]);
                sinLon[i] = std::sin(lon);
                cosLon[i] = std::cos(lon);
            }
            for (int j = 0; j < k; ++j) {
                const double lat = kPi<double> * (0.5 - sv[j]), cl = std::cos(lat), sl = std::sin(lat);
                if (cl <= 0) continue;
                for (int i = 0; i < k; ++i) {
                    Vec3d d{sinLon[i] * cl, sl, cosLon[i] * cl};
                    if (rotate) d = inv * d;
                    sampler.sample(d, val);
                    for (int c = 0; c < channels; ++c) acc[c] += cl * val[c];
                    total += cl;
                }
            }
        } else {
            for (int j = 0; j < k; ++j)
                for (int i = 0; i < k; ++i) {
                    const double wt = detail::solidAngleDensity(o.to, su[i], sv[j]);
                    if (wt <= 0) continue;
                    Vec3d d = faceToDirection(o.to, face, su[i], sv[j]);
                    if (rotate) d = inv * d;
                    sampler.sample(d, val);
                    for (int c = 0; c < channels; ++c) acc[c] += wt * val[c];
                    total += wt;
                }
        }
        if (total > 0) {
            for (int c = 0; c < channels; ++c) out[c] = float(acc[c] / total);
            return;
        }
        // Wholly outside a disk: the outside policy (Extend: the continuation's value).
        if (o.outside == Outside::Zero) { std::fill_n(out, channels, 0.0f); return; }
        Vec3d d = faceToDirection(o.to, face, uc, vc);
        if (rotate) d = inv * d;
        sampler.sample(d, out);
    };

    // Point filters: the directions of a whole output row at once (per-row and per-column
    // terms computed once: no trigonometry per texel for lat-long outputs), then the lookups.
    std::vector<double> colU(fw), colSin, colCos;
    for (int x = 0; x < fw; ++x) colU[x] = gridCentre<double>(o.grid, x, fw);
    if (o.to == Format::LatLong) {
        colSin.resize(fw);
        colCos.resize(fw);
        for (int x = 0; x < fw; ++x) {
            const double lon = 2 * kPi<double> * (0.5 - colU[x]);
            colSin[x] = std::sin(lon);
            colCos[x] = std::cos(lon);
        }
    }
    auto rowDirections = [&](int face, double v, std::vector<Vec3d>& dirs) {
        switch (o.to) {
            case Format::LatLong: {
                const double lat = kPi<double> * (0.5 - v), cl = std::cos(lat), sl = std::sin(lat);
                for (int x = 0; x < fw; ++x) dirs[x] = {colSin[x] * cl, sl, colCos[x] * cl};
                break;
            }
            case Format::Cube:
                for (int x = 0; x < fw; ++x) dirs[x] = cube::toDirection(face, colU[x], v);
                break;
            case Format::Sphere:
                for (int x = 0; x < fw; ++x) dirs[x] = sphere::toDirection(colU[x], v);
                break;
            case Format::Paraboloid:
                for (int x = 0; x < fw; ++x) dirs[x] = paraboloid::toDirection(face, colU[x], v);
                break;
        }
        if (rotate)
            for (auto& d : dirs) d = inv * d;
    };

    parallelFor(
        rows, o.threads,
        [&](std::int64_t begin, std::int64_t end, int worker) {
            std::vector<Vec3d> dirs(o.filter == Filter::Area ? 0 : fw);
            std::vector<FaceUV<double>> where(dirs.size());
            for (std::int64_t r = begin; r < end; ++r) {
                const int face = int(r / fh), y = int(r % fh);
                float* out = dst.face(face).row(y);
                if (o.filter == Filter::Area) {
                    for (int x = 0; x < fw; ++x, out += channels) areaTexel(face, x, y, out);
                    continue;
                }
                const double v = gridCentre<double>(o.grid, y, fh);
                rowDirections(face, v, dirs);
                for (int x = 0; x < fw; ++x) where[x] = sampler.locate(dirs[x]);
                for (int x = 0; x < std::min(fw, kPrefetchAhead); ++x) sampler.prefetch(where[x]);
                for (int x = 0; x < fw; ++x, out += channels) {
                    if (x + kPrefetchAhead < fw) sampler.prefetch(where[x + kPrefetchAhead]);
                    if (disk && o.outside == Outside::Zero && !uvInDomain(o.to, colU[x], v)) {
                        std::fill_n(out, channels, 0.0f);
                        continue;
                    }
                    sampler.sample(dirs[x], where[x], out);
                }
            }
            const std::int64_t n = done.fetch_add(end - begin) + (end - begin);
            if (worker == 0 && o.progress && !o.progress(double(n) / double(rows))) cancelled = true;
        },
        0, [&] { return cancelled.load(); });
    if (cancelled) throw Error(Error::Kind::Output, "convert: cancelled");
    if (o.progress) o.progress(1.0);

    if (stats) {
        stats->nonFiniteSource = bad;
        stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return dst;
}

}  // namespace envmap
