// Sampling analysis (envmap/analyze.h).
#include "envmap/analyze.h"

#include "envmap/error.h"
#include "envmap/parallel.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

namespace envmap {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPiD = kPi<double>;

// Double-double accumulator: sums of up to 10^11 terms keep ~30 digits, and the result does
// not depend on how the terms were grouped as long as the grouping is fixed.
struct DD {
    double hi = 0, lo = 0;
    void add(double x) {
        const double s = hi + x, bp = s - hi;
        lo += (hi - (s - bp)) + (x - bp);
        hi = s;
    }
    void addProduct(double m, double x) {
        const double p = m * x;
        add(p);
        lo += std::fma(m, x, -p);
    }
    void merge(const DD& o) {
        add(o.hi);
        lo += o.lo;
    }
    double value() const { return hi + lo; }
};

// Texel centre on an axis as an exact fraction c / d of s = 2u - 1.
struct Frac {
    std::int64_t c, d;
};
Frac centreFrac(Grid g, int i, int n) {
    if (g == Grid::Cell) return {2 * std::int64_t(i) + 1 - n, n};
    if (n <= 1) return {0, 1};
    return {2 * std::int64_t(i) - (n - 1), n - 1};
}

// Span of row y in the disk's Y = 1 - 2v (mirrored from 2v - 1).
TexelSpan diskYSpan(Grid g, int y, int n) { return texelSpan(g, y, n).mirrored(); }

// Largest angle between two of the directions.
double maxAngle(const Vec3d* d, int n) {
    double best = -1;
    int bi = 0, bj = 0;
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) {
            const Vec3d e = d[i] - d[j];
            const double c2 = glm::dot(e, e);
            if (c2 > best) {
                best = c2;
                bi = i;
                bj = j;
            }
        }
    if (best <= 0) return 0;
    return std::atan2(glm::length(glm::cross(d[bi], d[bj])), glm::dot(d[bi], d[bj]));
}

// Boundary points of texel ∩ unit disk (disk coordinates), see analyze.h, and the point of the
// texel nearest the centre.
int diskBoundaryPoints(TexelSpan sx, TexelSpan sy, Vec2d* out) {
    const std::int64_t ax[4] = {sx.a0, sx.a1, sx.a1, sx.a0}, ay[4] = {sy.a0, sy.a0, sy.a1, sy.a1};
    const double R = double(sx.d);
    Vec2d c[4];
    bool in[4];
    for (int k = 0; k < 4; ++k) {
        c[k] = {double(ax[k]) / R, double(ay[k]) / R};
        in[k] = ax[k] * ax[k] + ay[k] * ay[k] <= sx.d * sx.d;
    }
    struct Seg {
        Vec2d s, e;
    };
    Seg segs[4];
    int ns = 0, n = 0;
    for (int k = 0; k < 4; ++k) {
        const int m = (k + 1) % 4;
        const Vec2d p = c[k], q = c[m], d = q - p;
        if (in[k] && in[m]) {
            segs[ns++] = {p, q};
            continue;
        }
        const double A = glm::dot(d, d), B = glm::dot(p, d), C = glm::dot(p, p) - 1.0;
        const double disc = B * B - A * C;
        if (!(disc > 0)) continue;
        const double sq = std::sqrt(disc);
        const double tin = in[k] ? 0.0 : std::max(0.0, (-B - sq) / A);
        const double tout = in[m] ? 1.0 : std::min(1.0, (-B + sq) / A);
        if (!(tin < tout)) continue;
        segs[ns++] = {in[k] ? p : p + tin * d, in[m] ? q : p + tout * d};
    }
    // The point nearest the disk centre: the rim of a sphere map is one direction, so the
    // texel's extent is decided by how close to the centre it reaches.
    out[n++] = {std::clamp(0.0, c[0].x, c[2].x), std::clamp(0.0, c[0].y, c[2].y)};
    if (ns == 0) {
        if (sx.a0 <= 0 && sx.a1 >= 0 && sy.a0 <= 0 && sy.a1 >= 0)
            for (int k = 0; k < 8; ++k) out[n++] = {std::cos(k * kPiD / 4), std::sin(k * kPiD / 4)};
        return n;
    }
    for (int i = 0; i < ns; ++i) {
        out[n++] = segs[i].s;
        out[n++] = 0.5 * (segs[i].s + segs[i].e);
        const Vec2d a = segs[i].e, b = segs[(i + 1) % ns].s;
        if (a == b) continue;
        out[n++] = a;
        const double ta = std::atan2(a.y, a.x);
        double dth = std::atan2(a.x * b.y - a.y * b.x, glm::dot(a, b));
        if (dth < 0) dth += 2 * kPiD;
        for (int k = 1; k <= 3; ++k) out[n++] = {std::cos(ta + dth * k / 4), std::sin(ta + dth * k / 4)};
    }
    return n;
}

// Representatives of the symmetry classes of one fundamental row, with multiplicities
// (including the identical faces).
struct ClassTexel {
    int x, y;
    std::int64_t mult;
};

struct Fundamental {
    bool rowsAlike;  // Mapping::rowsAlike: all texels of a row are alike, else square symmetry
    int w, h, faces;
    int rows() const { return int((std::int64_t(h) + 1) / 2); }
    static std::int64_t mirrorMult(int i, int n) { return 2 * i == n - 1 ? 1 : 2; }
    template <class F> void forRow(int r, Grid g, F&& fn) const {
        const std::int64_t my = mirrorMult(r, h) * faces;
        if (rowsAlike) {
            if (g == Grid::Cell || w <= 2) {
                fn(ClassTexel{0, r, my * (g == Grid::Cell ? w : 2)});
            } else {
                fn(ClassTexel{0, r, my * 2});
                fn(ClassTexel{1, r, my * (w - 2)});
            }
            return;
        }
        for (int x = 0; x <= r; ++x) fn(ClassTexel{x, r, mirrorMult(x, w) * my * (x == r ? 1 : 2)});
    }
};

struct RowAcc {
    DD sumAll, sumInside;
    std::int64_t inside = 0, partial = 0, outside = 0;
    double minSa = kInf, maxSa = 0;
    double anisoMax = 0, anisoWorstMax = 0, angMax = 0, angMaxInside = 0;
    DD var;
};

std::uint32_t floatBits(double v) {
    const float f = float(v);
    std::uint32_t b;
    std::memcpy(&b, &f, sizeof b);
    return b;
}

int histBin(double x, const Histogram& h, int bins) {
    double t;
    if (h.logScale) t = (x > 0 ? std::log(x / h.lo) : -kInf) / std::log(h.hi / h.lo);
    else t = (x - h.lo) / (h.hi - h.lo);
    if (!(t >= 0)) return 0;  // also NaN
    return std::min(bins - 1, int(t * bins));
}

}  // namespace

void Histogram::normalise() {
    double s = 0;
    for (double c : counts) s += c;
    if (s > 0)
        for (double& c : counts) c /= s;
}

double texelSolidAngle(Format f, Grid g, int size, int, int x, int y) {
    return visit(f, [&](auto m) { return decltype(m)::texelSolidAngle(g, size, x, y); });
}

DiskCoverage texelCoverage(Format f, Grid g, int size, int x, int y) {
    if (!isDisk(f)) return DiskCoverage::Inside;
    return diskCoverage(texelSpan(g, x, size), diskYSpan(g, y, size));
}

namespace {

// Anisotropy of texel (x, y) of a face: at its centre and its worst over the texel. One
// overload per family of formats; the texel is already the canonical one of its class.
void anisotropyOf(cube::Mapping, Grid g, int w, int h, int x, int y, TexelDistortion& r) {
    const TexelSpan sx = texelSpan(g, x, w), sy = texelSpan(g, y, h);
    const double s = 2 * gridCentre<double>(g, x, w) - 1, t = 2 * gridCentre<double>(g, y, h) - 1;
    r.anisotropyCentre = cube::anisotropy(s, t);
    r.anisotropyWorst = cube::anisotropy(std::max(std::abs(sx.lo()), std::abs(sx.hi())),
                                         std::max(std::abs(sy.lo()), std::abs(sy.hi())));
}

void anisotropyOf(latlong::Mapping, Grid g, int w, int h, int, int y, TexelDistortion& r) {
    // cos(lat) = sin(colatitude), colatitude = (pi/2)(1 - |t|) from integers.
    auto cosAt = [](std::int64_t a, std::int64_t d) { return std::sin(0.5 * kPiD * double(d - std::abs(a)) / double(d)); };
    const Frac c = centreFrac(g, y, h);
    r.anisotropyCentre = latlong::anisotropy(g, w, cosAt(c.c, c.d));
    const TexelSpan sv = texelSpan(g, y, h);
    const std::int64_t minAbs = (sv.a0 <= 0 && sv.a1 >= 0) ? 0 : std::min(std::abs(sv.a0), std::abs(sv.a1));
    const std::int64_t maxAbs = std::max(std::abs(sv.a0), std::abs(sv.a1));
    r.anisotropyWorst =
        std::max(latlong::anisotropy(g, w, cosAt(minAbs, sv.d)), latlong::anisotropy(g, w, cosAt(maxAbs, sv.d)));
}

// Other square formats (the octahedral maps): the ratio of the Jacobian's singular values
// (Mapping::texelDensity) at the centre, and its largest value over the texel's corners,
// edge mid-points and centre (the maximum over a texel is not always at one of them; within
// the texel the ratio varies by O(1/N)).
template <class M> void anisotropyOf(M, Grid g, int w, int h, int x, int y, TexelDistortion& r) {
    auto ratio = [&](double u, double v) {
        const TexelDensity d = M::texelDensity(w, h, u, v);
        return d.maxPerRad / d.minPerRad;
    };
    r.anisotropyCentre = ratio(gridCentre<double>(g, x, w), gridCentre<double>(g, y, h));
    const Vec2d bu = gridTexelBounds<double>(g, x, w), bv = gridTexelBounds<double>(g, y, h);
    double worst = r.anisotropyCentre;
    for (double u : {bu.x, 0.5 * (bu.x + bu.y), bu.y})
        for (double v : {bv.x, 0.5 * (bv.x + bv.y), bv.y}) worst = std::max(worst, ratio(u, v));
    r.anisotropyWorst = worst;
}

// Disk formats: the anisotropy is a function of 1 - rho^2, evaluated from integers at the
// centre and at the texel's corner farthest from the disk centre (infinite where the rim cuts
// a sphere map's texel); the angular size spans the texel's part inside the disk.
template <class M>
    requires M::disk
TexelDistortion diskDistortion(Grid g, int w, int h, int x, int y) {
    TexelDistortion r;
    const TexelSpan sx = texelSpan(g, x, w), sy = diskYSpan(g, y, h);
    const DiskCoverage cov = diskCoverage(sx, sy);
    if (cov == DiskCoverage::Outside) return {0, 0, 0};
    const Frac cx = centreFrac(g, x, w), cy = centreFrac(g, y, h);
    const std::int64_t cr = cx.d * cx.d - cx.c * cx.c - cy.c * cy.c;  // (1 - rho^2) d^2 at the centre
    r.anisotropyCentre = cr >= 0 ? M::anisotropyFromOneMinusRho2(double(cr) / double(cx.d * cx.d)) : 0;
    const std::int64_t fx = std::max(std::abs(sx.a0), std::abs(sx.a1)), fy = std::max(std::abs(sy.a0), std::abs(sy.a1));
    const std::int64_t fr = sx.d * sx.d - fx * fx - fy * fy;
    r.anisotropyWorst = M::anisotropyFromOneMinusRho2(cov == DiskCoverage::Partial ? 0.0 : double(fr) / double(sx.d * sx.d));
    Vec2d pts[32];
    const int n = diskBoundaryPoints(sx, sy, pts);
    Vec3d dirs[32];
    for (int i = 0; i < n; ++i) dirs[i] = M::toDirection(0, 0.5 * (pts[i].x + 1), 0.5 * (1 - pts[i].y));
    r.angularSize = maxAngle(dirs, n);
    return r;
}

template <class M> TexelDistortion distortionOf(Grid g, int w, int h, int x, int y) {
    if constexpr (M::disk) {
        return diskDistortion<M>(g, w, h, x, y);
    } else {
        TexelDistortion r;
        anisotropyOf(M{}, g, w, h, x, y, r);
        // Angular size: the widest pair among the texel's corners and edge mid-points.
        const Vec2d bu = gridTexelBounds<double>(g, x, w), bv = gridTexelBounds<double>(g, y, h);
        const double us[3] = {bu.x, 0.5 * (bu.x + bu.y), bu.y}, vs[3] = {bv.x, 0.5 * (bv.x + bv.y), bv.y};
        Vec3d dirs[8];
        int n = 0;
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i)
                if (i != 1 || j != 1) dirs[n++] = M::toDirection(0, us[i], vs[j]);
        r.angularSize = maxAngle(dirs, n);
        return r;
    }
}

}  // namespace

TexelDistortion texelDistortion(Format f, Grid g, int size, int, int x, int y) {
    const FaceDims dims = faceDims(f, size);
    const int w = dims.width, h = dims.height;
    return visit(f, [&](auto m) {
        using M = decltype(m);
        // Evaluate on the canonical texel of the symmetry class (face 0, mirrored into the
        // first quadrant, transposed; any column of a lat-long row) so that equal texels get
        // equal bits.
        int cx = x, cy = std::min(y, h - 1 - y);
        if constexpr (M::rowsAlike) {
            cx = (g == Grid::Node && (x == 0 || x == w - 1)) || w <= 2 ? 0 : (g == Grid::Node ? 1 : 0);
        } else {
            cx = std::min(x, w - 1 - x);
            if (cx > cy) std::swap(cx, cy);
        }
        return distortionOf<M>(g, w, h, cx, cy);
    });
}

EnvMap samplingMap(Format f, int size, Grid g, SamplingQuantity q, int threads) {
    EnvMap m(f, size, 1, g);
    const int w = m.faceWidth(), h = m.faceHeight(), faces = m.faceCount();
    parallelFor(std::int64_t(faces) * h, threads, [&](std::int64_t b, std::int64_t e, int) {
        for (std::int64_t row = b; row < e; ++row) {
            const int face = int(row / h), y = int(row % h);
            float* out = m.face(face).row(y);
            for (int x = 0; x < w; ++x) {
                double v = 0;
                switch (q) {
                    case SamplingQuantity::SolidAngle: v = texelSolidAngle(f, g, size, face, x, y); break;
                    case SamplingQuantity::Anisotropy: v = texelDistortion(f, g, size, face, x, y).anisotropyCentre; break;
                    case SamplingQuantity::AnisotropyWorst: v = texelDistortion(f, g, size, face, x, y).anisotropyWorst; break;
                    case SamplingQuantity::AngularSize: v = texelDistortion(f, g, size, face, x, y).angularSize; break;
                    case SamplingQuantity::Coverage: {
                        const DiskCoverage c = texelCoverage(f, g, size, x, y);
                        v = c == DiskCoverage::Inside ? 1.0 : c == DiskCoverage::Partial ? 0.5 : 0.0;
                        break;
                    }
                }
                out[x] = float(v);
            }
        }
    }, 1);
    return m;
}

std::int64_t texelCount(Format f, int size) {
    const FaceDims d = faceDims(f, size);
    return std::int64_t(d.width) * d.height * faceCount(f);
}

int sizeForBudget(Format f, std::int64_t texels) {
    if (texels <= 0) return 0;
    return visit(f, [&](auto m) -> int {
        using M = decltype(m);
        auto count = [](std::int64_t n) {
            const FaceDims d = M::dims(int(n));
            return std::int64_t(d.width) * d.height * M::faces;
        };
        // Texels per size^2 (cube 6, lat-long 1/2, sphere 1, paraboloid 2), for the first guess.
        const double k = double(count(1024)) / (1024.0 * 1024.0);
        std::int64_t n = std::int64_t(std::sqrt(double(texels) / k)) + 2;
        n = std::min<std::int64_t>(n, 1 << 22);
        for (; n >= 1; --n)
            if (M::validSize(int(n)) && count(n) <= texels) return int(n);
        return 0;
    });
}

namespace {

// The map being analysed, walked one fundamental row (symmetry class) at a time.
struct Subject {
    Format f;
    Grid g;
    int size;
    Fundamental fund;
    template <class F> void forRow(int r, F&& fn) const { fund.forRow(r, g, fn); }
};

// Per-worker bin counts: one vector per parallelFor worker, summed over workers in order.
using WorkerBins = std::vector<std::vector<std::int64_t>>;
WorkerBins workerBins(int workers, int bins) {
    return WorkerBins(workers, std::vector<std::int64_t>(std::max(bins, 0), 0));
}

// The median is selected on the float bits of the anisotropy, 16 bits per pass.
constexpr std::uint32_t kHalfBins = 1u << 16;

// Radix-select step: the bin that holds rank `rank`, `below` advanced past the counts of the
// bins before it; kHalfBins if all the counts together do not reach the rank.
std::uint32_t selectBin(const WorkerBins& counts, std::int64_t rank, std::int64_t& below) {
    for (std::uint32_t bin = 0; bin < kHalfBins; ++bin) {
        std::int64_t c = 0;
        for (const auto& w : counts) c += w[bin];
        if (below + c > rank) return bin;
        below += c;
    }
    return kHalfBins;
}

float floatFromBits(std::uint32_t bits) {
    float v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
}

SamplingStats describeMap(Format f, int size, Grid g) {
    const FaceDims dims = faceDims(f, size);
    SamplingStats st;
    st.format = f;
    st.grid = g;
    st.size = size;
    st.faceWidth = dims.width;
    st.faceHeight = dims.height;
    st.faces = faceCount(f);
    const double texels = double(dims.width) * double(dims.height) * double(st.faces);
    if (texels > double(kMaxPixels))
        throw Error(Error::Kind::Usage, "analyze: a " + std::string(toString(f)) + " map of size " + std::to_string(size) +
                                            " has " + std::to_string(std::llround(texels)) + " texels; at most " +
                                            std::to_string(kMaxPixels) + " (kMaxPixels) can be analysed");
    st.texels = std::int64_t(dims.width) * dims.height * st.faces;
    return st;
}

// Pass 1, one class of texels: sums, counts, extremes, and the high 16 bits of the centre
// anisotropy of the texels wholly inside (for the median).
void firstPassTexel(const Subject& s, const ClassTexel& t, RowAcc& a, std::vector<std::int64_t>& high) {
    const double sa = texelSolidAngle(s.f, s.g, s.size, 0, t.x, t.y);
    a.sumAll.addProduct(double(t.mult), sa);
    const DiskCoverage cov = texelCoverage(s.f, s.g, s.size, t.x, t.y);
    if (cov == DiskCoverage::Outside) {
        a.outside += t.mult;
        return;
    }
    const TexelDistortion d = texelDistortion(s.f, s.g, s.size, 0, t.x, t.y);
    a.anisoWorstMax = std::max(a.anisoWorstMax, d.anisotropyWorst);
    a.angMax = std::max(a.angMax, d.angularSize);
    if (cov == DiskCoverage::Partial) {
        a.partial += t.mult;
        return;
    }
    a.inside += t.mult;
    a.sumInside.addProduct(double(t.mult), sa);
    a.minSa = std::min(a.minSa, sa);
    a.maxSa = std::max(a.maxSa, sa);
    a.anisoMax = std::max(a.anisoMax, d.anisotropyCentre);
    a.angMaxInside = std::max(a.angMaxInside, d.angularSize);
    high[floatBits(d.anisotropyCentre) >> 16] += t.mult;
}

void firstPass(const Subject& s, int threads, std::vector<RowAcc>& acc, WorkerBins& high) {
    parallelFor(std::int64_t(acc.size()), threads, [&](std::int64_t b, std::int64_t e, int worker) {
        for (std::int64_t r = b; r < e; ++r)
            s.forRow(int(r), [&](const ClassTexel& t) { firstPassTexel(s, t, acc[r], high[worker]); });
    }, 1);
}

// The rows' pass-1 accumulators merged in row order (fixed, so the sums do not depend on
// the thread count).
RowAcc mergeRows(const std::vector<RowAcc>& acc) {
    RowAcc tot;
    for (const RowAcc& a : acc) {
        tot.sumAll.merge(a.sumAll);
        tot.sumInside.merge(a.sumInside);
        tot.inside += a.inside;
        tot.partial += a.partial;
        tot.outside += a.outside;
        tot.minSa = std::min(tot.minSa, a.minSa);
        tot.maxSa = std::max(tot.maxSa, a.maxSa);
        tot.anisoMax = std::max(tot.anisoMax, a.anisoMax);
        tot.anisoWorstMax = std::max(tot.anisoWorstMax, a.anisoWorstMax);
        tot.angMax = std::max(tot.angMax, a.angMax);
        tot.angMaxInside = std::max(tot.angMaxInside, a.angMaxInside);
    }
    return tot;
}

// What pass 1 decides over all texels used, partial ones included.
void setUsage(SamplingStats& st, const RowAcc& tot) {
    st.insideTexels = tot.inside;
    st.partialTexels = tot.partial;
    st.usedTexels = tot.inside + tot.partial;
    st.totalSolidAngle = tot.sumAll.value();
    st.unusedFraction = double(tot.outside) / double(st.texels);
    st.maxAngularSize = tot.angMax;
    st.maxAngularSizeInside = tot.angMaxInside;
    st.anisotropyMaxInTexel = tot.anisoWorstMax;
}

// What pass 1 decides over the texels wholly inside (at least one).
void setInside(SamplingStats& st, const RowAcc& tot) {
    st.minSolidAngle = tot.minSa;
    st.maxSolidAngle = tot.maxSa;
    st.meanSolidAngle = tot.sumInside.value() / double(tot.inside);
    st.ratioMaxMin = tot.maxSa / tot.minSa;
    st.anisotropyMax = tot.anisoMax;
}

// Pass 2 inputs and per-worker outputs: the median's high bin, the mean and the histograms'
// ranges from pass 1; the median's low 16 bits and the histogram counts per worker.
struct SecondPass {
    std::uint32_t highBin;
    double mean, uniform;
    const Histogram &solidAngle, &anisotropy;
    int bins;
    WorkerBins low, solidAngleCounts, anisotropyCounts;
};

// Pass 2, one class of texels wholly inside: variance about the mean, histograms, the
// median's low bits.
void secondPassTexel(const Subject& s, const ClassTexel& t, RowAcc& a, SecondPass& p, int worker) {
    if (texelCoverage(s.f, s.g, s.size, t.x, t.y) != DiskCoverage::Inside) return;
    const double sa = texelSolidAngle(s.f, s.g, s.size, 0, t.x, t.y);
    a.var.addProduct(double(t.mult), (sa - p.mean) * (sa - p.mean));
    const double an = texelDistortion(s.f, s.g, s.size, 0, t.x, t.y).anisotropyCentre;
    const std::uint32_t bits = floatBits(an);
    if ((bits >> 16) == p.highBin) p.low[worker][bits & 0xffffu] += t.mult;
    if (p.bins > 0) {
        p.solidAngleCounts[worker][histBin(sa / p.uniform, p.solidAngle, p.bins)] += t.mult;
        p.anisotropyCounts[worker][histBin(an, p.anisotropy, p.bins)] += t.mult;
    }
}

void secondPass(const Subject& s, int threads, std::vector<RowAcc>& acc, SecondPass& p) {
    parallelFor(std::int64_t(acc.size()), threads, [&](std::int64_t b, std::int64_t e, int worker) {
        for (std::int64_t r = b; r < e; ++r)
            s.forRow(int(r), [&](const ClassTexel& t) { secondPassTexel(s, t, acc[r], p, worker); });
    }, 1);
}

// The workers' histogram counts, added in worker order.
void addHistogramCounts(SamplingStats& st, const SecondPass& p, int workers) {
    for (int k = 0; k < p.bins; ++k)
        for (int w = 0; w < workers; ++w) {
            st.solidAngleHistogram.counts[k] += double(p.solidAngleCounts[w][k]);
            st.anisotropyHistogram.counts[k] += double(p.anisotropyCounts[w][k]);
        }
}

// Effective resolution against the ideal equal-area map (see SamplingStats).
void setEfficiency(SamplingStats& st, double uniform) {
    st.idealAngularSize = std::sqrt(2.0 * uniform);
    st.effectiveTexelsSolidAngle = 4 * kPiD / st.maxSolidAngle;
    st.efficiencySolidAngle = st.effectiveTexelsSolidAngle / double(st.texels);
    if (st.maxAngularSize > 0) {
        st.effectiveTexelsAngular = 8 * kPiD / (st.maxAngularSize * st.maxAngularSize);
        st.efficiencyAngular = st.effectiveTexelsAngular / double(st.texels);
    }
}

}  // namespace

SamplingStats analyzeSampling(Format f, int size, Grid g, const AnalyzeOptions& o) {
    SamplingStats st = describeMap(f, size, g);
    const Fundamental fund{visit(f, [](auto m) { return decltype(m)::rowsAlike; }), st.faceWidth, st.faceHeight, st.faces};
    const Subject s{f, g, size, fund};
    const int workers = resolveThreads(o.threads);
    const double uniform = 4 * kPiD / double(st.texels);

    std::vector<RowAcc> acc(fund.rows());
    WorkerBins high = workerBins(workers, int(kHalfBins));
    firstPass(s, o.threads, acc, high);
    const RowAcc tot = mergeRows(acc);
    setUsage(st, tot);
    if (tot.inside == 0) return st;  // (a 1 x 1 disk map: its only texel is cut by the rim)
    setInside(st, tot);

    // The median's high bits: lower median, rank (inside - 1) / 2.
    const std::int64_t rank = (tot.inside - 1) / 2;
    std::int64_t below = 0;
    std::uint32_t highBin = selectBin(high, rank, below);
    if (highBin == kHalfBins) highBin = 0;

    const int bins = o.histogramBins;
    st.solidAngleHistogram = {o.solidAngleLo, o.solidAngleHi, true, std::vector<double>(std::max(bins, 0), 0.0)};
    st.anisotropyHistogram = {o.anisotropyLo, o.anisotropyHi, true, std::vector<double>(std::max(bins, 0), 0.0)};
    SecondPass p{highBin, st.meanSolidAngle, uniform, st.solidAngleHistogram, st.anisotropyHistogram, bins,
                 workerBins(workers, int(kHalfBins)), workerBins(workers, bins), workerBins(workers, bins)};
    secondPass(s, o.threads, acc, p);
    DD var;
    for (const RowAcc& a : acc) var.merge(a.var);
    st.cv = std::sqrt(std::max(0.0, var.value() / double(tot.inside))) / p.mean;
    if (const std::uint32_t lowBin = selectBin(p.low, rank, below); lowBin != kHalfBins)
        st.anisotropyMedian = floatFromBits((highBin << 16) | lowBin);
    addHistogramCounts(st, p, workers);
    setEfficiency(st, uniform);
    return st;
}

}  // namespace envmap
