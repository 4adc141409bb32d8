// The area filter on the CPU: each output texel is the solid-angle-weighted mean of the
// source over the texel's footprint on the sphere. Two ways to integrate it, chosen per
// output texel:
//
// Footprint integral (mild ratios, enlargements): the source's bilinear reconstruction is
// integrated with a k.u x k.v midpoint rule in the output texel's (u, v). Each count follows
// how many source texels the footprint spans along that axis: sub-samples are at most
// 1/kOversample of a source texel apart along the lines they are taken on,
//     k.u = ceil(kOversample * (the footprint's length along u, in source texels)),
// measured by chords between the source texel coordinates of the texel's corners, edge
// midpoints and centre, up to kMaxArea (RowCounts). Weights are the output mapping's
// dOmega/(du dv) at each sub-sample (the rule's error is O(1/k^2)); normalising by their sum
// keeps a constant map constant to rounding. Texels that a disk's rim cuts get at least
// AREA_RIM_MIN sub-samples per axis, and only the inside ones count. shaders/convert.frag
// mirrors this on the GPU with the same counts, sub-samples and weights. Its cost is
// O(output * k.u * k.v): about kOversample^2 sub-samples per source texel the footprints
// cover, plus a few per output texel; k.u or k.v reaches kMaxArea only across the parallels
// next to a lat-long source's poles, whose columns all meet there.
//
// Conservative remapping (reductions): where every source texel is at most 1/kSplatRatio of
// the output texel's extent (the source's sparsest density over the output's densest) and the
// output texel is at most kMaxAnisotropy times longer than wide (disks' rims aside), the
// texel is instead the mean of the source texels (box reconstruction: texel values are texel
// averages) weighted by their overlap with it. One pass over the source distributes each
// texel's exact solid angle (Mapping::texelSolidAngle) over the output texels its footprint
// covers: the footprint's four corners, mapped to the output's texel coordinates, make a
// quadrilateral, and each output texel receives the texel's solid angle times the share of
// the quadrilateral's area clipped to it. Texels whose corners fall on different faces or
// across a seam, a pole, a disk's rim or a kink of the output (Mapping::smoothPiece), or whose box spans more than kMaxSpan output
// texels per axis, are cut into kHardSplit^2 sub-cells instead, each given whole to the
// output texel holding its centre. Every source texel's solid angle is handed out exactly
// once, so the energy sum(Omega * value) is kept, and the output value sum(w * value) / sum(w) keeps a constant map constant to rounding.
// This is first-order conservative remapping (P. W. Jones, "First- and Second-Order
// Conservative Remapping Schemes for Grids in Spherical Coordinates", Monthly Weather Review
// 127, 1999), with the footprints' edges straightened in the output's (u, v). Its cost is
// O(source + output). The sums are kept per fixed chunk of source rows (kSplatChunks, or
// fewer so that they fit kSplatBudget) and added in chunk order, so the result does not
// depend on the thread count.
//
// Where the two meet (kSplatRatio) their results agree to the bounds of
// tests/unit/test_area_splat.cpp; docs/performance.md has the measurements behind the choice.
// The GPU (shaders/convert.frag) runs the footprint integral everywhere.
#include "envmap/formats.h"
#include "kernels.h"
#include "shared_constants.h"

#include "envmap/parallel.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <vector>

namespace envmap::detail {

namespace {

constexpr int kMaxArea = shared::AREA_MAX;              // at most 32 x 32 sub-samples per output texel
constexpr double kOversample = shared::AREA_OVERSAMPLE;  // sub-samples per source texel, per axis
constexpr double kSplatRatio = 4.0;       // remap where source texels are <= 1/4 of the output texel
constexpr double kMaxAnisotropy = 4.0;  // ... and the output texel is at most 4:1 (disks aside)
constexpr int kMaxSpan = 4;               // output texels per axis a source texel's box may split over
constexpr int kHardSplit = 4;             // sub-cells per axis of a texel that is not clipped
constexpr int kSplatChunks = 8;           // fixed chunks of source rows, each with its own sums...
constexpr std::size_t kSplatBudget = std::size_t(128) << 20;  // ... fewer when they would pass 128 MiB

// Sub-samples along an output texel's u and v.
struct AreaCounts {
    int u = 1, v = 1;
};

// ceil(ratio) within [1, kMaxArea]; the ratio is clamped before the conversion to int: it
// reaches ~1e13 at a lat-long pole or the sphere map's rim, where int(ratio) would be
// undefined behaviour (and a NaN from a degenerate point takes the cap).
inline int countFor(double ratio) { return ratio < kMaxArea ? std::max(1, int(std::ceil(ratio))) : kMaxArea; }

// A point of an output texel's footprint in the source: its direction (unit length for sources
// of several faces), where it falls there, and (sources of several faces) the source's densest
// texels per radian at that place.
struct SourcePoint {
    Vec3d d;
    FaceUV<double> p;
    double density = 0;
};

// Length in source texels of the chord between two points of the source. One-face sources:
// between their texel coordinates; a lat-long's columns wrap and a pole is a whole row (a
// point there takes the other's column); each half of an octahedral map's outer edge
// continues on the other half (a half-turn about the edge's midpoint) and its four corners
// are one point, so the chord is the shortest to b or to one of its images across the edges
// and corners. Sources of several faces (cube, EAC, paraboloid): the chord between the two
// unit directions (2 sin(angle / 2), short of the angle by angle^2 / 24 of it) times the
// denser end's densest texels per radian, which does not depend on which face a point on an
// edge or rim was given to.
template <class S> double sourceChord(const SourcePoint& a, const SourcePoint& b, double sx, double sy) {
    if constexpr (S::faces > 1) {
        return glm::length(a.d - b.d) * std::max(a.density, b.density);
    } else {
        double du = b.p.u - a.p.u;
        const double dv = b.p.v - a.p.v;
        if constexpr (S::seams == Seams::Wrap) {
            if (std::min(a.p.v, b.p.v) <= shared::AREA_POLE || std::max(a.p.v, b.p.v) >= 1 - shared::AREA_POLE) du = 0;
            du -= std::floor(du + 0.5);
        }
        double len = std::hypot(du * sx, dv * sy);
        if constexpr (S::seams == Seams::OctahedralFold) {
            const double u = b.p.u, v = b.p.v;
            const Vec2d image[8] = {{-u, 1 - v},     {2 - u, 1 - v}, {1 - u, -v},    {1 - u, 2 - v},
                                    {u - 1, v - 1}, {u + 1, v - 1}, {u - 1, v + 1}, {u + 1, v + 1}};
            for (const Vec2d& q : image) len = std::min(len, std::hypot((q.x - a.p.u) * sx, (q.y - a.p.v) * sy));
        }
        return len;
    }
}

// Sub-samples along u and v for the output texels of one row of format M read from source
// format S: along each axis, the footprint's length in source texels times kOversample (so
// that sub-samples are at most 1/kOversample of a source texel apart along the rows and
// columns they are taken on), up to kMaxArea. The length along u is the longest of the
// texel's top edge, middle line and bottom edge, each measured as two chords (sourceChord:
// edge to centre and on) between the points' places in the source; along v likewise. The
// count follows the footprint's extent along each axis, as anisotropic texture filtering
// measures a pixel's footprint by the lengths of its two edges in texels (P. S. Heckbert,
// "Fundamentals of Texture Mapping and Image Warping", UC Berkeley, 1989; OpenGL's
// EXT_texture_filter_anisotropic, Px and Py). Neighbours share their points: the edges are
// the grid's texel bounds taken once per line of the grid (texel x's left edge, the last
// texel's right edge), so a texel's right edge is its neighbour's left one and a row's
// bottom edge is the next row's top one, and the counts do not depend on where a worker's
// rows begin.
template <class M, class S> class RowCounts {
public:
    explicit RowCounts(const ConvertJob& job) : job_(job) {
        const Grid g = job.options.grid;
        const int fw = job.dst.faceWidth(), fh = job.dst.faceHeight(), sw = job.source.faceWidth(), sh = job.source.faceHeight();
        const bool cell = job.source.grid() == Grid::Cell;
        sx_ = cell ? sw : std::max(sw - 1, 1);
        sy_ = cell ? sh : std::max(sh - 1, 1);
        // u of the points along a line: texel x's left edge at 2x, its centre at 2x + 1.
        u_.resize(2 * std::size_t(fw) + 1);
        for (int x = 0; x < fw; ++x) {
            u_[2 * std::size_t(x)] = gridTexelBounds<double>(g, x, fw).x;
            u_[2 * std::size_t(x) + 1] = gridCentre<double>(g, x, fw);
        }
        u_.back() = gridTexelBounds<double>(g, fw - 1, fw).y;
        edgeV_.resize(std::size_t(fh) + 1);
        for (int y = 0; y < fh; ++y) edgeV_[std::size_t(y)] = gridTexelBounds<double>(g, y, fh).x;
        edgeV_.back() = gridTexelBounds<double>(g, fh - 1, fh).y;
        for (Line* l : {&top_, &mid_, &bottom_}) {
            l->p.resize(u_.size());
            l->h.resize(u_.size() - 1);
        }
        k_.resize(std::size_t(fw));
    }

    // The counts of row y of `face`, one per texel; consecutive rows reuse the top edge.
    const std::vector<AreaCounts>& row(int face, int y) {
        const ConvertOptions& o = job_.options;
        const int fw = job_.dst.faceWidth(), fh = job_.dst.faceHeight();
        if (face == face_ && y == y_ + 1) std::swap(top_, bottom_);
        else line(face, edgeV_[std::size_t(y)], top_);
        line(face, gridCentre<double>(o.grid, y, fh), mid_);
        line(face, edgeV_[std::size_t(y) + 1], bottom_);
        face_ = face;
        y_ = y;
        for (int x = 0; x < fw; ++x) {
            const std::size_t i = 2 * std::size_t(x);
            double lu = 0, lv = 0;
            for (const Line* l : {&top_, &mid_, &bottom_}) lu = std::max(lu, l->h[i] + l->h[i + 1]);
            for (std::size_t c = i; c <= i + 2; ++c)
                lv = std::max(lv, sourceChord<S>(top_.p[c], mid_.p[c], sx_, sy_) + sourceChord<S>(mid_.p[c], bottom_.p[c], sx_, sy_));
            AreaCounts k{countFor(kOversample * lu), countFor(kOversample * lv)};
            if constexpr (M::disk) {  // a texel the rim cuts is integrated over its inside part only
                const Vec2d bu = gridTexelBounds<double>(o.grid, x, fw), bv = gridTexelBounds<double>(o.grid, y, fh);
                const bool c0 = M::inDomain(bu.x, bv.x), c1 = M::inDomain(bu.y, bv.x), c2 = M::inDomain(bu.x, bv.y),
                           c3 = M::inDomain(bu.y, bv.y);
                if (!(c0 && c1 && c2 && c3) && (c0 || c1 || c2 || c3 || M::inDomain(u_[i + 1], mid_.v)))
                    k = {std::max(k.u, shared::AREA_RIM_MIN), std::max(k.v, shared::AREA_RIM_MIN)};
            }
            k_[std::size_t(x)] = k;
        }
        return k_;
    }

private:
    // The points of one line of the grid (v fixed) and the chords between neighbours.
    struct Line {
        double v = 0;
        std::vector<SourcePoint> p;
        std::vector<double> h;
    };
    void line(int face, double v, Line& l) const {
        const int sw = job_.source.faceWidth(), sh = job_.source.faceHeight();
        l.v = v;
        for (std::size_t i = 0; i < u_.size(); ++i) {
            SourcePoint& q = l.p[i];
            q.d = job_.sourceDirection(M::toDirection(face, u_[i], v));
            q.p = S::toFace(q.d);
            if constexpr (S::faces > 1) {
                q.d = glm::normalize(q.d);
                q.density = S::texelDensity(sw, sh, q.p.u, q.p.v).maxPerRad;
            }
        }
        for (std::size_t i = 0; i + 1 < u_.size(); ++i) l.h[i] = sourceChord<S>(l.p[i], l.p[i + 1], sx_, sy_);
    }

    const ConvertJob& job_;
    double sx_ = 1, sy_ = 1;
    std::vector<double> u_, edgeV_;
    Line top_, mid_, bottom_;
    std::vector<AreaCounts> k_;
    int face_ = -1, y_ = -1;
};

// Weighted sum over the k.u x k.v sub-samples at su[i] x sv[j]; returns the total weight. Each
// row of sub-samples is looked up as one batch (EnvSampler::locateRow and sampleRow: SIMD
// places for a lat-long source, the same values as sample()'s to 1 ulp of the place).
// `rows` is the worker's scratch for formats with M::Rows.
template <class M>
double integrate(const ConvertJob& job, int face, AreaCounts k, const double* su, const double* sv, RowsOf<M>& rows,
                 double* acc) {
    const int channels = job.dst.channels();
    double total = 0;
    Vec3d dirs[kMaxArea];
    double wts[kMaxArea];
    FaceUV<double> where[kMaxArea];
    float vals[kMaxArea * 4];
    // The n directions in dirs with weights wts, looked up and accumulated.
    auto addRow = [&](int n) {
        if (n == 0) return;
        if (job.rotate)
            for (int i = 0; i < n; ++i) dirs[i] = job.toSource * dirs[i];
        job.sampler.locateRow(n, dirs, where);
        job.sampler.sampleRow(n, dirs, where, vals);
        for (int i = 0; i < n; ++i) {
            for (int c = 0; c < channels; ++c) acc[c] += wts[i] * vals[i * channels + c];
            total += wts[i];
        }
    };
    if constexpr (requires { M::Rows::rowWeight(0.0); }) {
        // Separable formats (lat-long): the trigonometry of each column and row once (k.u + k.v,
        // not k.u k.v), and a weight that depends on the row alone (its constant factor cancels
        // in the normalisation).
        rows.assign(su, k.u);
        for (int j = 0; j < k.v; ++j) {
            const double wt = M::Rows::rowWeight(sv[j]);
            if (wt <= 0) continue;
            rows.directions(face, sv[j], dirs);
            std::fill_n(wts, k.u, wt);
            addRow(k.u);
        }
    } else if constexpr (requires { typename M::Rows; } && !M::disk) {
        // Formats with row directions (the cube): the row's directions at once, every weight
        // positive.
        rows.assign(su, k.u);
        for (int j = 0; j < k.v; ++j) {
            rows.directions(face, sv[j], dirs);
            for (int i = 0; i < k.u; ++i) wts[i] = M::solidAngleDensity(su[i], sv[j]);
            addRow(k.u);
        }
    } else {
        for (int j = 0; j < k.v; ++j) {
            int n = 0;
            for (int i = 0; i < k.u; ++i) {
                const double wt = M::solidAngleDensity(su[i], sv[j]);
                if (wt > 0) {
                    dirs[n] = M::toDirection(face, su[i], sv[j]);
                    wts[n++] = wt;
                }
            }
            addRow(n);
        }
    }
    return total;
}

template <class M, class S>
void areaTexel(const ConvertJob& job, int face, int x, int y, AreaCounts k, RowsOf<M>& rows, float* out) {
    const ConvertOptions& o = job.options;
    const int fw = job.dst.faceWidth(), fh = job.dst.faceHeight(), channels = job.dst.channels();
    const Vec2d bu = gridTexelBounds<double>(o.grid, x, fw), bv = gridTexelBounds<double>(o.grid, y, fh);
    const double uc = gridCentre<double>(o.grid, x, fw), vc = gridCentre<double>(o.grid, y, fh);
    double su[kMaxArea], sv[kMaxArea];
    for (int i = 0; i < k.u; ++i) su[i] = bu.x + (i + 0.5) / k.u * (bu.y - bu.x);
    for (int j = 0; j < k.v; ++j) sv[j] = bv.x + (j + 0.5) / k.v * (bv.y - bv.x);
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

// Texel coordinate where texel i covers [i, i + 1) for either grid (clipped at a node
// grid's ends).
inline double texelCoord(Grid g, double u, int n) { return gridToTexel<double>(g, u, n) + 0.5; }

// Signed area of a polygon (shoelace formula).
inline double polygonArea(const Vec2d* p, int n) {
    double a = 0;
    for (int i = 0; i < n; ++i) {
        const Vec2d& q = p[i];
        const Vec2d& r = p[(i + 1) % n];
        a += q.x * r.y - r.x * q.y;
    }
    return 0.5 * a;
}

// Area and centroid of a polygon.
inline double polygonCentroid(const Vec2d* p, int n, Vec2d& centroid) {
    double a = 0;
    Vec2d c(0.0);
    for (int i = 0; i < n; ++i) {
        const Vec2d& q = p[i];
        const Vec2d& r = p[(i + 1) % n];
        const double cross = q.x * r.y - r.x * q.y;
        a += cross;
        c += (q + r) * cross;
    }
    centroid = std::abs(a) > 0 ? c / (3.0 * a) : p[0];
    return std::abs(0.5 * a);
}

// Area of quadrilateral `quad` inside the unit square [i, i + 1] x [j, j + 1], and the
// centroid of that part: Sutherland and Hodgman's clipping ("Reentrant Polygon Clipping",
// CACM 17(1), 1974) against its four sides.
inline double clippedArea(const Vec2d (&quad)[4], int i, int j, Vec2d& centroid) {
    Vec2d a[12], b[12];
    int n = 4;
    std::copy(quad, quad + 4, a);
    auto clip = [&](int axis, double bound, bool keepBelow) {
        int m = 0;
        for (int k = 0; k < n; ++k) {
            const Vec2d& p = a[k];
            const Vec2d& q = a[(k + 1) % n];
            const double dp = keepBelow ? bound - p[axis] : p[axis] - bound, dq = keepBelow ? bound - q[axis] : q[axis] - bound;
            if (dp >= 0) b[m++] = p;
            if ((dp >= 0) != (dq >= 0)) b[m++] = p + (q - p) * (dp / (dp - dq));
        }
        n = m;
        std::copy(b, b + m, a);
    };
    clip(0, i, false);
    clip(0, i + 1, true);
    clip(1, j, false);
    clip(1, j + 1, true);
    return n >= 3 ? polygonCentroid(a, n, centroid) : 0.0;
}

// Inverse of texelCoord.
inline double texelToUv(Grid g, double t, int n) { return g == Grid::Cell ? t / n : n > 1 ? (t - 0.5) / (n - 1) : 0.5; }

// The conservative remapping's sums: per output texel, sum(w * value) per channel, then sum(w);
// and whether the texel takes them (remapHere), which also tells the remapping which source
// texels it may pass over.
struct SplatSums {
    int stride = 0;
    std::vector<double> sums;
    std::vector<std::uint8_t> here;
    const double* at(std::size_t texel) const { return sums.data() + texel * std::size_t(stride); }
};

// Whether output texel (face, x, y) of format M takes the remapped value: the source's
// sparsest density, where the texel centre falls in it, at least kSplatRatio times the
// output's densest.
template <class M, class S> bool remapHere(const ConvertJob& job, int face, double uc, double vc) {
    const FaceUV<double> sp = S::toFace(job.sourceDirection(M::toDirection(face, uc, vc)));
    const double src = S::texelDensity(job.source.faceWidth(), job.source.faceHeight(), sp.u, sp.v).minPerRad;
    const TexelDensity out = M::texelDensity(job.dst.faceWidth(), job.dst.faceHeight(), uc, vc);
    // Next to a lat-long output's poles (texels up to 20:1) the remapping's straightened edges
    // cost more than the footprint integral's quadrature (3x its error at the pole rows); at a
    // disk's rim it is the other way round (the integral loses 1e-2 of a sun's energy there).
    return src >= kSplatRatio * out.maxPerRad && (M::disk || out.maxPerRad <= kMaxAnisotropy * out.minPerRad);
}

// One chunk of source rows [begin, end) distributed into `acc`.
// A source texel whose footprint reaches only texels that keep the footprint integral is
// passed over: no texel that reads the sums would receive any of it, so they come out the same.
template <class M, class S>
void remapChunk(const ConvertJob& job, const std::vector<double>& omega, const std::vector<std::uint8_t>& here,
                std::int64_t begin, std::int64_t end, double* acc) {
    const EnvMap& src = job.source;
    const Grid sg = src.grid(), og = job.options.grid;
    const int sw = src.faceWidth(), sh = src.faceHeight(), channels = src.channels(), stride = channels + 1;
    const int fw = job.dst.faceWidth(), fh = job.dst.faceHeight();
    const bool repair = job.options.nan == NanPolicy::Repair;
    const Mat3d toOutput = glm::transpose(job.toSource);
    auto target = [&](int face, double u, double v) {
        const Vec3d d = S::toDirection(face, u, v);
        return M::toFace(job.rotate ? toOutput * d : d);
    };
    std::vector<FaceUV<double>> top(std::size_t(sw) + 1), bottom(std::size_t(sw) + 1), centres(static_cast<std::size_t>(sw));
    std::vector<double> ub(std::size_t(sw) + 1), uc(static_cast<std::size_t>(sw));
    for (int x = 0; x <= sw; ++x) ub[std::size_t(x)] = x < sw ? gridTexelBounds<double>(sg, x, sw).x : gridTexelBounds<double>(sg, sw - 1, sw).y;
    for (int x = 0; x < sw; ++x) uc[std::size_t(x)] = gridCentre<double>(sg, x, sw);
    // The corners' and centres' directions a row at a time (S's RowsOf: the same vectors as
    // S::toDirection), then their places in the output.
    const RowsOf<S> edgeRows(ub.data(), sw + 1), centreRows(uc.data(), sw);
    std::vector<Vec3d> dirs(std::size_t(sw) + 1);
    auto place = [&](const RowsOf<S>& rows, int face, double v, std::vector<FaceUV<double>>& to) {
        rows.directions(face, v, dirs.data());
        for (std::size_t i = 0; i < to.size(); ++i) to[i] = M::toFace(job.rotate ? toOutput * dirs[i] : dirs[i]);
    };
    float value[4];
    for (std::int64_t r = begin; r < end; ++r) {
        const int face = int(r / sh), y = int(r % sh);
        const Vec2d bv = gridTexelBounds<double>(sg, y, sh);
        const double vc = gridCentre<double>(sg, y, sh);
        // The corners of the row's top edge are the previous row's bottom edge.
        if (r > begin && y > 0) std::swap(top, bottom);
        else place(edgeRows, face, bv.x, top);
        place(edgeRows, face, bv.y, bottom);
        place(centreRows, face, vc, centres);
        const ConstImageView in = src.face(face);
        const double* om = omega.data() + std::size_t(y) * sw;
        for (int x = 0; x < sw; ++x) {
            const double w = om[x];
            if (!(w > 0)) continue;  // wholly outside a disk
            const float* texel = in.at(x, y);
            for (int c = 0; c < channels; ++c) value[c] = repair && !std::isfinite(texel[c]) ? 0.0f : texel[c];
            auto add = [&](int tf, int tx, int ty, double wt) {
                double* a = acc + (std::size_t(tf * fh + ty) * fw + std::size_t(tx)) * std::size_t(stride);
                for (int c = 0; c < channels; ++c) a[c] += wt * value[c];
                a[channels] += wt;
            };
            const FaceUV<double> c[4] = {top[std::size_t(x)], top[std::size_t(x) + 1], bottom[std::size_t(x)], bottom[std::size_t(x) + 1]};
            const FaceUV<double>& centre = centres[std::size_t(x)];
            double u0 = centre.u, u1 = centre.u, v0 = centre.v, v1 = centre.v;
            bool split = true;
            for (const FaceUV<double>& q : c) {
                split &= q.face == centre.face;
                u0 = std::min(u0, q.u), u1 = std::max(u1, q.u), v0 = std::min(v0, q.v), v1 = std::max(v1, q.v);
            }
            // A box across a seam or a pole is not the footprint: it wraps (u spans most of [0, 1]).
            split &= u1 - u0 < 0.5 && v1 - v0 < 0.5;
            // Nor is a quadrilateral across a kink or a fold of the output (the octahedral maps).
            if constexpr (requires { M::smoothPiece(0.0, 0.0); }) {
                const int piece = M::smoothPiece(centre.u, centre.v);
                for (const FaceUV<double>& q : c) split &= M::smoothPiece(q.u, q.v) == piece;
            }
            if constexpr (M::disk) split &= M::inDomain(u0, v0) && M::inDomain(u1, v0) && M::inDomain(u0, v1) && M::inDomain(u1, v1);
            const double tu0 = std::clamp(texelCoord(og, u0, fw), 0.0, double(fw)), tu1 = std::clamp(texelCoord(og, u1, fw), 0.0, double(fw));
            const double tv0 = std::clamp(texelCoord(og, v0, fh), 0.0, double(fh)), tv1 = std::clamp(texelCoord(og, v1, fh), 0.0, double(fh));
            const int x0 = std::min(fw - 1, int(tu0)), x1 = std::min(fw - 1, int(tu1));
            const int y0 = std::min(fh - 1, int(tv0)), y1 = std::min(fh - 1, int(tv1));
            if (!split || x1 - x0 >= kMaxSpan || y1 - y0 >= kMaxSpan) {
                // Whole sub-cells (kHardSplit^2 of them) to the texels holding their centres.
                const double su = (ub[std::size_t(x) + 1] - ub[std::size_t(x)]) / kHardSplit, sv = (bv.y - bv.x) / kHardSplit;
                for (int j = 0; j < kHardSplit; ++j)
                    for (int i = 0; i < kHardSplit; ++i) {
                        const FaceUV<double> q = target(face, ub[std::size_t(x)] + (i + 0.5) * su, bv.x + (j + 0.5) * sv);
                        add(q.face, std::clamp(int(texelCoord(og, q.u, fw)), 0, fw - 1),
                            std::clamp(int(texelCoord(og, q.v, fh)), 0, fh - 1), w / (kHardSplit * kHardSplit));
                    }
                continue;
            }
            // From here it adds to texels of [x0, x1] x [y0, y1] of centre.face only.
            bool needed = false;
            for (int j = y0; j <= y1 && !needed; ++j)
                for (int i = x0; i <= x1; ++i) needed |= here[std::size_t(centre.face * fh + j) * fw + std::size_t(i)] != 0;
            if (!needed) continue;
            if (x0 == x1 && y0 == y1) {
                add(centre.face, x0, y0, w);
                continue;
            }
            // The footprint as the quadrilateral of its corners in output texel coordinates,
            // clipped to each output texel it reaches: its share is the clipped area's.
            const Vec2d quad[4] = {{texelCoord(og, c[0].u, fw), texelCoord(og, c[0].v, fh)},
                                   {texelCoord(og, c[1].u, fw), texelCoord(og, c[1].v, fh)},
                                   {texelCoord(og, c[3].u, fw), texelCoord(og, c[3].v, fh)},
                                   {texelCoord(og, c[2].u, fw), texelCoord(og, c[2].v, fh)}};
            // Each part weighted by the output's dOmega/(du dv) at its centroid: where that
            // varies fast (next to a lat-long output's poles) area alone would misplace the
            // solid angle.
            double area[kMaxSpan * kMaxSpan], total = 0, weighted = 0;
            for (int j = y0; j <= y1; ++j)
                for (int i = x0; i <= x1; ++i) {
                    Vec2d g;
                    double& a = area[(j - y0) * kMaxSpan + (i - x0)];
                    a = clippedArea(quad, i, j, g);
                    total += a;
                    if (a > 0) a *= M::solidAngleDensity(texelToUv(og, g.x, fw), texelToUv(og, g.y, fh));
                    weighted += a;
                }
            const double whole = std::abs(polygonArea(quad, 4));
            if (total > 0.999 * whole && weighted > 0) {
                total = weighted;
                for (int j = y0; j <= y1; ++j)
                    for (int i = x0; i <= x1; ++i)
                        if (const double a = area[(j - y0) * kMaxSpan + (i - x0)]; a > 0) add(centre.face, i, j, w * (a / total));
                continue;
            }
            // A folded quadrilateral (next to a singular point of the output mapping): the box.
            double fu[kMaxSpan], fv[kMaxSpan];
            auto fractions = [](double t0, double t1, int i0, int i1, double* f) {
                if (i0 == i1 || !(t1 > t0)) {
                    f[0] = 1;
                    for (int i = 1; i <= i1 - i0; ++i) f[i] = 0;
                    return;
                }
                for (int i = i0; i <= i1; ++i) f[i - i0] = (std::min(t1, double(i + 1)) - std::max(t0, double(i))) / (t1 - t0);
            };
            fractions(tu0, tu1, x0, x1, fu);
            fractions(tv0, tv1, y0, y1, fv);
            for (int j = y0; j <= y1; ++j)
                for (int i = x0; i <= x1; ++i)
                    if (const double f = fu[i - x0] * fv[j - y0]; f > 0) add(centre.face, i, j, w * f);
        }
    }
}

// The remapping's sums over the whole source, or null where no output texel takes them
// (the source is not kSplatRatio times denser than the output anywhere).
template <class M, class S> std::shared_ptr<const SplatSums> remapSums(const ConvertJob& job) {
    const EnvMap& src = job.source;
    const double ratio = S::cubeEquivalent(src.size()) / M::cubeEquivalent(job.dst.size());
    if (ratio < kSplatRatio) return nullptr;
    const int sw = src.faceWidth(), sh = src.faceHeight(), stride = src.channels() + 1;
    auto out = std::make_shared<SplatSums>();
    out->stride = stride;
    // Which output texels take the sums; none: no pass over the source at all.
    const int fw = job.dst.faceWidth(), fh = job.dst.faceHeight();
    out->here.assign(job.dst.texelCount(), 0);
    std::atomic<bool> any{false};
    parallelFor(std::int64_t(fh) * job.dst.faceCount(), job.options.threads, [&](std::int64_t b, std::int64_t e, int) {
        bool found = false;
        for (std::int64_t r = b; r < e; ++r) {
            const int face = int(r / fh), y = int(r % fh);
            const double vc = gridCentre<double>(job.options.grid, y, fh);
            for (int x = 0; x < fw; ++x) {
                const bool h = remapHere<M, S>(job, face, gridCentre<double>(job.options.grid, x, fw), vc);
                out->here[std::size_t(r) * fw + std::size_t(x)] = h;
                found |= h;
            }
        }
        if (found) any = true;
    });
    if (!any) return nullptr;
    // Exact solid angles of one face's texels (every face has the same ones).
    std::vector<double> omega(std::size_t(sw) * sh);
    parallelFor(sh, job.options.threads, [&](std::int64_t b, std::int64_t e, int) {
        for (std::int64_t y = b; y < e; ++y) {
            double* row = omega.data() + std::size_t(y) * sw;
            if constexpr (S::rowsAlike) std::fill_n(row, sw, S::texelSolidAngle(src.grid(), src.size(), 0, int(y)));
            else
                for (int x = 0; x < sw; ++x) row[x] = S::texelSolidAngle(src.grid(), src.size(), x, int(y));
        }
    });
    const std::size_t size = job.dst.texelCount() * std::size_t(stride);
    const std::int64_t rows = std::int64_t(sh) * src.faceCount();
    const int chunks = int(std::clamp<std::int64_t>(std::int64_t(kSplatBudget / (size * sizeof(double))), 1,
                                                    std::min<std::int64_t>(kSplatChunks, rows)));
    std::vector<std::vector<double>> partial(static_cast<std::size_t>(chunks));
    parallelFor(
        chunks, job.options.threads,
        [&](std::int64_t b, std::int64_t e, int) {
            for (std::int64_t i = b; i < e; ++i) {
                std::vector<double>& acc = partial[std::size_t(i)];
                acc.assign(size, 0.0);
                remapChunk<M, S>(job, omega, out->here, rows * i / chunks, rows * (i + 1) / chunks, acc.data());
            }
        },
        1);
    out->sums = std::move(partial[0]);
    parallelFor(std::int64_t(size), job.options.threads, [&](std::int64_t b, std::int64_t e, int) {
        for (std::size_t i = 1; i < partial.size(); ++i)
            for (std::int64_t j = b; j < e; ++j) out->sums[std::size_t(j)] += partial[i][std::size_t(j)];
    });
    return out;
}

template <class M, class S> RowRange areaRows(const ConvertJob& job, bool allowRemap) {
    std::shared_ptr<const SplatSums> remap = allowRemap ? remapSums<M, S>(job) : nullptr;
    return [&job, remap](std::int64_t begin, std::int64_t end) {
        EnvMap& dst = job.dst;
        const int fw = dst.faceWidth(), fh = dst.faceHeight(), channels = dst.channels();
        RowsOf<M> rows;
        RowCounts<M, S> counts(job);
        for (std::int64_t r = begin; r < end; ++r) {
            const int face = int(r / fh), y = int(r % fh);
            float* out = dst.face(face).row(y);
            // The row's sub-sample counts, made once its first texel needs the footprint
            // integral (rows the remapping fills whole need none).
            const std::vector<AreaCounts>* k = nullptr;
            for (int x = 0; x < fw; ++x, out += channels) {
                if (remap) {
                    const std::size_t t = std::size_t(r) * fw + std::size_t(x);
                    const double* s = remap->at(t);
                    if (s[channels] > 0 && remap->here[t]) {
                        for (int c = 0; c < channels; ++c) out[c] = float(s[c] / s[channels]);
                        continue;
                    }
                }
                if (!k) k = &counts.row(face, y);
                areaTexel<M, S>(job, face, x, y, (*k)[std::size_t(x)], rows, out);
            }
        }
    };
}

}  // namespace

RowRange areaKernel(const ConvertJob& job, bool remap) {
    return visit(job.options.to, [&](auto m) {
        return visit(job.source.format(), [&](auto s) { return areaRows<decltype(m), decltype(s)>(job, remap); });
    });
}

}  // namespace envmap::detail
