#include "envmap/sampler.h"

#include "envmap/error.h"
#include "envmap/mapping/cube.h"
#include "envmap/mapping/latlong.h"
#include "envmap/mapping/paraboloid.h"
#include "envmap/mapping/sphere.h"
#include "envmap/formats.h"
#include "simd/rows.h"

#include <algorithm>
#include <cmath>

namespace envmap {

namespace {

int nearestIndex(Grid g, double u, int n) {
    if (g == Grid::Cell) return std::clamp(int(std::floor(u * n)), 0, n - 1);
    return n > 1 ? std::clamp(int(std::lround(u * (n - 1))), 0, n - 1) : 0;
}

// Integer texel coordinates and weights of a bilinear footprint.
struct Footprint {
    int x0, y0, x1, y1;
    float fx, fy;
};

Footprint footprint(Grid g, double u, double v, int w, int h) {
    const double tx = gridToTexel(g, u, w), ty = gridToTexel(g, v, h);
    int x0 = int(std::floor(tx)), y0 = int(std::floor(ty));
    if (g == Grid::Node) {  // texel centres span [0, n-1]: stay inside
        x0 = std::clamp(x0, 0, std::max(0, w - 2));
        y0 = std::clamp(y0, 0, std::max(0, h - 2));
    } else {  // cell grids: one border texel on each side
        x0 = std::clamp(x0, -1, w - 1);
        y0 = std::clamp(y0, -1, h - 1);
    }
    Footprint f;
    f.x0 = x0;
    f.y0 = y0;
    f.x1 = std::min(x0 + 1, g == Grid::Node ? w - 1 : w);
    f.y1 = std::min(y0 + 1, g == Grid::Node ? h - 1 : h);
    f.fx = float(std::clamp(tx - x0, 0.0, 1.0));
    f.fy = float(std::clamp(ty - y0, 0.0, 1.0));
    return f;
}

}  // namespace

struct EnvSampler::Tables {
    // Cube (cell grid) borders, two texels deep: per face the rows y = -2, -1, h, h+1 (w+4
    // texels each, x = -2 .. w+1), then the columns x = -2, -1, w, w+1 (h texels each).
    std::vector<float> borders;
    int borderStride = 0;
    // Disk formats: [first, last] texel column inside the disk for each row (last < first if none).
    std::vector<int> spanFirst, spanLast;
    // Guard texels: for rows y = -2 .. h+1, up to two runs of outside texels near the disk.
    struct GuardRun {
        int x0 = 0, x1 = -1;
        std::size_t offset = 0;
    };
    std::vector<GuardRun> guardRuns;  // 2 per row
    std::vector<float> guardValues;   // [face][guard texel][channel]
    std::size_t guardCount = 0;
    std::vector<float> rimMean;       // DiskRimPoint: mean of the outermost texel ring
    // sampleRow's SIMD bilinear lookups (simd/rows.h), set up once per source; `simd` is false
    // where they do not apply (other filters, channel counts or layouts).
    bool simd = false;
    detail::BilinearSource bilinear;
};

// Faces stacked as rows of one image (EnvMap's storage), under 2^31 floats in all: the
// layout and the int32 offsets of the SIMD lookups.
static bool stackedFaces(const EnvMap& m) {
    const float* base = m.face(0).data;
    const std::ptrdiff_t stride = m.face(0).rowStride, h = m.faceHeight();
    if (double(m.faceCount()) * double(h) * double(stride) >= 2147483647.0) return false;
    for (int f = 0; f < m.faceCount(); ++f)
        if (m.face(f).data != base + f * h * stride) return false;
    return true;
}

EnvSampler::~EnvSampler() = default;

inline bool EnvSampler::inside(int x, int y) const {
    return y >= 0 && y < h_ && x >= t_->spanFirst[std::size_t(y)] && x <= t_->spanLast[std::size_t(y)];
}

EnvSampler::EnvSampler(const EnvMap& map, Filter filter, bool repairNonFinite)
    : map_(map), filter_(filter), seams_(seamsOf(map.format())), repair_(repairNonFinite), t_(std::make_unique<Tables>()) {
    if (filter == Filter::Area)
        throw Error(Error::Kind::Usage, "EnvSampler: 'area' is not a point filter (use nearest, bilinear or bicubic)");
    if (map.empty()) throw Error(Error::Kind::Usage, "EnvSampler: the map is empty");
    w_ = map.faceWidth();
    h_ = map.faceHeight();
    c_ = map.channels();
    for (int f = 0; f < map.faceCount(); ++f) base_[f] = map.face(f).data;
    stride_ = map.face(0).rowStride;
    if (isDisk(map.format())) buildGuards();
    if (seams_ == Seams::CubeEdges && map.grid() == Grid::Cell) buildCubeBorders();
    // Bilinear lookups of 1, 3 or 4 channels run in SIMD lanes (simd/bilinear_row.cpp).
    // Prefetching pays where the source is larger than the caches nearest the core
    // (measured: lat-long 2048 -> cube 256 0.84x the time, cube 256 -> lat-long 1024 1.14x).
    t_->simd = filter == Filter::Bilinear && (c_ == 1 || c_ == 3 || c_ == 4) && stackedFaces(map);
    if (t_->simd) {
        constexpr double kPrefetchBytes = 8 << 20;
        const bool node = map.grid() == Grid::Node;
        detail::BilinearSource& b = t_->bilinear;
        b.data = base_[0];
        b.stride = stride_;
        b.width = w_;
        b.height = h_;
        b.channels = c_;
        b.scaleX = node ? (w_ > 1 ? double(w_ - 1) : 0.0) : double(w_);
        b.scaleY = node ? (h_ > 1 ? double(h_ - 1) : 0.0) : double(h_);
        b.offset = node ? 0.0 : 0.5;
        b.repair = repair_;
        b.prefetch = double(map.faceCount()) * h_ * double(stride_) * sizeof(float) > kPrefetchBytes;
    }
    // Node grids: a bilinear footprint of these formats never leaves the face (their texel
    // centres lie on its edges); only the SIMD lookups read them directly.
    direct_ = (seams_ == Seams::CubeEdges || seams_ == Seams::Wrap || seams_ == Seams::OctahedralFold) &&
              ((map.grid() == Grid::Cell && filter != Filter::Bicubic) || (map.grid() == Grid::Node && t_->simd));
}

std::size_t EnvSampler::borderSlot(int face, int x, int y) const {
    const int row = w_ + 4;
    int s;
    if (y < 0) s = (y + 2) * row + (x + 2);
    else if (y >= h_) s = 2 * row + (y - h_) * row + (x + 2);
    else if (x < 0) s = 4 * row + (x + 2) * h_ + y;
    else s = 4 * row + 2 * h_ + (x - w_) * h_ + y;
    return (std::size_t(face) * t_->borderStride + s) * c_;
}

// Cube faces (cell grid): the texel beyond an edge is the neighbouring face's texel that
// contains the extrapolated texel centre (Mapping::extendedPoint: the cube's face plane
// continued, the equi-angular cube's face angles continued, projected onto the
// neighbour). The texel diagonally beyond a corner is the mean of the three texels that
// meet there; the rest of each 2x2 corner block repeats it.
void EnvSampler::buildCubeBorders() {
    t_->borderStride = 4 * (w_ + 4) + 4 * h_;
    t_->borders.assign(std::size_t(6) * t_->borderStride * c_, 0.0f);
    auto slot = [&](int face, int x, int y) { return t_->borders.data() + borderSlot(face, x, y); };
    auto neighbour = [&](int face, int x, int y) -> const float* {
        const double u = (x + 0.5) / w_, v = (y + 0.5) / h_;
        const FaceUV<double> p = visit(map_.format(), [&](auto m) -> FaceUV<double> {
            using M = decltype(m);
            if constexpr (requires { M::extendedPoint(face, u, v); }) return M::toFace(M::extendedPoint(face, u, v));
            else return {};  // only formats with Seams::CubeEdges get here
        });
        return texel(p.face, nearestIndex(Grid::Cell, p.u, w_), nearestIndex(Grid::Cell, p.v, h_));
    };
    for (int f = 0; f < 6; ++f) {
        for (int ring : {-2, -1}) {
            for (int x = 0; x < w_; ++x) {
                std::copy_n(neighbour(f, x, ring), c_, slot(f, x, ring));
                std::copy_n(neighbour(f, x, h_ - 1 - ring), c_, slot(f, x, h_ - 1 - ring));
            }
            for (int y = 0; y < h_; ++y) {
                std::copy_n(neighbour(f, ring, y), c_, slot(f, ring, y));
                std::copy_n(neighbour(f, w_ - 1 - ring, y), c_, slot(f, w_ - 1 - ring, y));
            }
        }
        const int cx[2] = {-1, w_}, cy[2] = {-1, h_};
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j) {
                const int ex = std::clamp(cx[i], 0, w_ - 1), ey = std::clamp(cy[j], 0, h_ - 1);
                const float* a = texel(f, ex, ey);
                const float* b = slot(f, cx[i], ey);
                const float* c = slot(f, ex, cy[j]);
                float corner[4];
                // In double: no overflow near FLT_MAX, and three equal values give that value exactly.
                for (int k = 0; k < c_; ++k)
                    corner[k] = float((double(tap(a, k)) + double(tap(b, k)) + double(tap(c, k))) / 3.0);
                const int dx = i == 0 ? -1 : 1, dy = j == 0 ? -1 : 1;
                for (int oy = 0; oy < 2; ++oy)
                    for (int ox = 0; ox < 2; ++ox) std::copy_n(corner, c_, slot(f, cx[i] + dx * ox, cy[j] + dy * oy));
            }
    }
}

void EnvSampler::interiorBilinear(int face, double u, double v, float* out) const {
    const Footprint fp = footprint(map_.grid(), u, v, w_, h_);
    const int xs[2] = {fp.x0, fp.x1}, ys[2] = {fp.y0, fp.y1};
    const float wx[2] = {1 - fp.fx, fp.fx}, wy[2] = {1 - fp.fy, fp.fy};
    std::fill_n(out, c_, 0.0f);
    float total = 0;
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            if (!inside(xs[i], ys[j])) continue;
            const float wt = wx[i] * wy[j];
            const float* t = texel(face, xs[i], ys[j]);
            for (int k = 0; k < c_; ++k) out[k] += wt * tap(t, k);
            total += wt;
        }
    if (total > 1e-6f) {
        for (int k = 0; k < c_; ++k) out[k] /= total;
        return;
    }
    // No inside tap with weight: the nearest inside texel along the same radius.
    const Vec2d p = sphere::toDisk(u, v);  // same disk coordinates for both disk formats
    const double rho = std::sqrt(p.x * p.x + p.y * p.y);
    const Grid g = map_.grid();
    for (double r = std::min(rho, 1.0); r >= 0.0; r -= 0.25 / w_) {
        const Vec2d q = rho > 0 ? p * (r / rho) : Vec2d(0.0);
        const int px = nearestIndex(g, (q.x + 1.0) * 0.5, w_), py = nearestIndex(g, (1.0 - q.y) * 0.5, h_);
        if (inside(px, py)) {
            for (int k = 0; k < c_; ++k) out[k] = tap(texel(face, px, py), k);
            return;
        }
    }
    for (int k = 0; k < c_; ++k) out[k] = tap(texel(face, w_ / 2, h_ / 2), k);
}

// Guard texels of disk formats: every outside texel within three texels of an inside one, on
// rows -2 .. h+1 and columns -2 .. w+1 (covers the bicubic footprint of any point of the disk).
void EnvSampler::buildGuards() {
    t_->spanFirst.assign(h_, 0);
    t_->spanLast.assign(h_, -1);
    for (int y = 0; y < h_; ++y) {
        for (int x = 0; x < w_; ++x)
            if (map_.texelInDomain(0, x, y)) { t_->spanFirst[y] = x; break; }
        for (int x = w_ - 1; x >= 0; --x)
            if (map_.texelInDomain(0, x, y)) { t_->spanLast[y] = x; break; }
    }
    const int rows = h_ + 4;
    t_->guardRuns.assign(std::size_t(rows) * 2, Tables::GuardRun{});
    t_->guardCount = 0;
    for (int y = -2; y <= h_ + 1; ++y) {
        int lo = w_ + 2, hi = -3;
        for (int yy = y - 3; yy <= y + 3; ++yy)
            if (yy >= 0 && yy < h_ && t_->spanLast[yy] >= t_->spanFirst[yy]) {
                lo = std::min(lo, t_->spanFirst[yy] - 3);
                hi = std::max(hi, t_->spanLast[yy] + 3);
            }
        lo = std::max(lo, -2);
        hi = std::min(hi, w_ + 1);
        if (hi < lo) continue;
        Tables::GuardRun* run = &t_->guardRuns[std::size_t(y + 2) * 2];
        if (y >= 0 && y < h_ && t_->spanLast[y] >= t_->spanFirst[y]) {
            run[0] = {lo, t_->spanFirst[y] - 1, 0};
            run[1] = {t_->spanLast[y] + 1, hi, 0};
        } else {
            run[0] = {lo, hi, 0};
        }
        for (int i = 0; i < 2; ++i) {
            run[i].offset = t_->guardCount;
            if (run[i].x1 >= run[i].x0) t_->guardCount += std::size_t(run[i].x1 - run[i].x0 + 1);
        }
    }
    const int faces = map_.faceCount();
    const Grid g = map_.grid();
    t_->guardValues.assign(std::size_t(faces) * t_->guardCount * c_, 0.0f);
    for (int f = 0; f < faces; ++f)
        for (int y = -2; y <= h_ + 1; ++y)
            for (int i = 0; i < 2; ++i) {
                const Tables::GuardRun& run = t_->guardRuns[std::size_t(y + 2) * 2 + i];
                for (int x = run.x0; x <= run.x1; ++x) {
                    float* out = t_->guardValues.data() + (std::size_t(f) * t_->guardCount + run.offset + (x - run.x0)) * c_;
                    const double u = gridCentre<double>(g, x, w_), v = gridCentre<double>(g, y, h_);
                    if (seams_ == Seams::DiskHalves) {
                        // The continuation lands strictly inside the other half (radius 1/rho).
                        const FaceUV<double> p = paraboloid::toFace(paraboloid::toDirection(f, u, v));
                        interiorBilinear(p.face, p.u, p.v, out);
                    } else {
                        const Vec2d p = sphere::toDisk(u, v);
                        const double rho = std::sqrt(p.x * p.x + p.y * p.y);
                        const double r = std::max(0.0, 1.0 - 1.0 / w_);
                        const Vec2d q = rho > 0 ? p * (r / rho) : Vec2d(0.0);
                        interiorBilinear(f, (q.x + 1.0) * 0.5, (1.0 - q.y) * 0.5, out);
                    }
                }
            }
    if (seams_ == Seams::DiskRimPoint) {
        t_->rimMean.assign(c_, 0.0f);
        std::vector<double> sum(c_, 0.0);
        long n = 0;
        const double ring = 1.0 - 2.0 / w_;
        for (int y = 0; y < h_; ++y)
            for (int x = t_->spanFirst[y]; x <= t_->spanLast[y]; ++x) {
                const Vec2d p = sphere::toDisk(gridCentre<double>(g, x, w_), gridCentre<double>(g, y, h_));
                if (std::sqrt(p.x * p.x + p.y * p.y) < ring) continue;
                const float* t = texel(0, x, y);
                for (int k = 0; k < c_; ++k) sum[k] += tap(t, k);
                ++n;
            }
        if (n == 0)  // no texel centre in the outer ring (tiny node-grid maps): every texel
            for (int y = 0; y < h_; ++y)
                for (int x = 0; x < w_; ++x, ++n) {
                    const float* t = texel(0, x, y);
                    for (int k = 0; k < c_; ++k) sum[k] += tap(t, k);
                }
        for (int k = 0; k < c_; ++k) t_->rimMean[k] = float(sum[k] / double(n));
    }
}

const float* EnvSampler::guard(int face, int x, int y) const {
    if (y >= -2 && y <= h_ + 1)
        for (int i = 0; i < 2; ++i) {
            const Tables::GuardRun& run = t_->guardRuns[std::size_t(y + 2) * 2 + i];
            if (x >= run.x0 && x <= run.x1)
                return t_->guardValues.data() + (std::size_t(face) * t_->guardCount + run.offset + (x - run.x0)) * c_;
        }
    // Not reachable by a footprint of a point in the disk; nearest inside texel of the row.
    y = std::clamp(y, 0, h_ - 1);
    if (t_->spanLast[y] < t_->spanFirst[y]) return texel(face, w_ / 2, h_ / 2);
    return texel(face, std::clamp(x, t_->spanFirst[y], t_->spanLast[y]), y);
}

const float* EnvSampler::border(int face, int x, int y) const {
    const Grid g = map_.grid();
    if (seams_ == Seams::CubeEdges && g == Grid::Cell)
        return t_->borders.data() + borderSlot(face, std::clamp(x, -2, w_ + 1), std::clamp(y, -2, h_ + 1));
    if (seams_ == Seams::Wrap && g == Grid::Cell) {
        // Over a pole: the mirrored row, half a turn around. Across the seam: wrap.
        if (y < 0) { y = std::min(-1 - y, h_ - 1); x += w_ / 2; }
        else if (y >= h_) { y = std::max(2 * h_ - 1 - y, 0); x += w_ / 2; }
        x = ((x % w_) + w_) % w_;
        return texel(0, x, y);
    }
    if (seams_ == Seams::OctahedralFold && g == Grid::Cell) {
        // The square folded across each edge (foldOctahedralSquare): row -1 - k is row k read
        // backwards, column -1 - k is column k read upside down, and likewise past the far
        // edges; past a corner both folds apply, so the four corner texels meet there.
        if (x < 0) { x = -1 - x; y = h_ - 1 - y; }
        else if (x >= w_) { x = 2 * w_ - 1 - x; y = h_ - 1 - y; }
        if (y < 0) { y = -1 - y; x = w_ - 1 - x; }
        else if (y >= h_) { y = 2 * h_ - 1 - y; x = w_ - 1 - x; }
        return texel(0, std::clamp(x, 0, w_ - 1), std::clamp(y, 0, h_ - 1));
    }
    // Node grids keep their boundary texels on the boundary: clamp.
    return texel(face, std::clamp(x, 0, w_ - 1), std::clamp(y, 0, h_ - 1));
}

const float* EnvSampler::fetch(int face, int x, int y) const {
    if (!t_->spanFirst.empty()) return inside(x, y) ? texel(face, x, y) : guard(face, x, y);
    if (x >= 0 && x < w_ && y >= 0 && y < h_) return texel(face, x, y);
    return border(face, x, y);
}

void EnvSampler::bilinear(int face, double u, double v, float* out) const {
    const Footprint fp = footprint(map_.grid(), u, v, w_, h_);
    const float* a = fetch(face, fp.x0, fp.y0);
    const float* b = fetch(face, fp.x1, fp.y0);
    const float* c = fetch(face, fp.x0, fp.y1);
    const float* d = fetch(face, fp.x1, fp.y1);
    // The weighted sum in double: equal taps come back as their value (the weights' sum is 1
    // to 1e-16, far below a float ulp), values near +-FLT_MAX cannot overflow, and an Inf tap
    // stays Inf as in the GPU's float sum.
    const double fx = fp.fx, fy = fp.fy;
    const double w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
    for (int k = 0; k < c_; ++k)
        out[k] = float(w00 * tap(a, k) + w10 * tap(b, k) + w01 * tap(c, k) + w11 * tap(d, k));
}

// Catmull-Rom weights for taps at -1, 0, 1, 2 around fraction t.
static void catmullRom(float t, float w[4]) {
    const float t2 = t * t, t3 = t2 * t;
    w[0] = 0.5f * (-t3 + 2 * t2 - t);
    w[1] = 0.5f * (3 * t3 - 5 * t2 + 2);
    w[2] = 0.5f * (-3 * t3 + 4 * t2 + t);
    w[3] = 0.5f * (t3 - t2);
}

void EnvSampler::bicubic(int face, double u, double v, float* out) const {
    const Footprint fp = footprint(map_.grid(), u, v, w_, h_);
    float wx[4], wy[4];
    catmullRom(fp.fx, wx);
    catmullRom(fp.fy, wy);
    float lo[4], hi[4];
    for (int k = 0; k < c_; ++k) {
        out[k] = 0;
        lo[k] = INFINITY;
        hi[k] = -INFINITY;
    }
    const bool node = map_.grid() == Grid::Node;
    for (int j = 0; j < 4; ++j) {
        int y = fp.y0 - 1 + j;
        if (node) y = std::clamp(y, 0, h_ - 1);
        for (int i = 0; i < 4; ++i) {
            int x = fp.x0 - 1 + i;
            if (node) x = std::clamp(x, 0, w_ - 1);
            const float* t = fetch(face, x, y);
            const float wt = wx[i] * wy[j];
            const bool central = (i == 1 || i == 2) && (j == 1 || j == 2);
            for (int k = 0; k < c_; ++k) {
                const float tv = tap(t, k);
                out[k] += wt * tv;
                if (central) {
                    lo[k] = std::min(lo[k], tv);
                    hi[k] = std::max(hi[k], tv);
                }
            }
        }
    }
    for (int k = 0; k < c_; ++k) out[k] = std::clamp(out[k], lo[k], hi[k]);
}

void EnvSampler::interpolate(int face, double u, double v, float* out) const {
    if (filter_ == Filter::Bicubic) bicubic(face, u, v, out);
    else bilinear(face, u, v, out);
}

void EnvSampler::sampleFace(int face, double u, double v, float* out) const {
    if (filter_ == Filter::Nearest) {
        const Grid g = map_.grid();
        const float* t = fetch(face, nearestIndex(g, u, w_), nearestIndex(g, v, h_));
        for (int k = 0; k < c_; ++k) out[k] = tap(t, k);
        return;
    }
    interpolate(face, u, v, out);
    if (seams_ == Seams::DiskRimPoint) {
        const Vec2d p = sphere::toDisk(u, v);
        const double rho = std::sqrt(p.x * p.x + p.y * p.y), rho0 = std::max(0.0, 1.0 - 1.0 / w_);
        if (rho > rho0) {
            const float t = float(std::min(1.0, (rho - rho0) / (1.0 - rho0)));
            for (int k = 0; k < c_; ++k) out[k] += t * (t_->rimMean[k] - out[k]);
        }
    }
}

// One paraboloid half's bilinear value for unit direction n, also slightly beyond its rim.
void EnvSampler::sampleHalf(int half, const Vec3d& n, float* out) const {
    const double den = 1.0 + (half == paraboloid::Front ? n.z : -n.z);
    interpolate(half, (n.x / den + 1.0) * 0.5, (1.0 - n.y / den) * 0.5, out);
}

FaceUV<double> EnvSampler::locate(const Vec3d& d) const {
    return visit(map_.format(), [&](auto m) { return decltype(m)::toFace(d); });
}

void EnvSampler::prefetch(const FaceUV<double>& p) const {
    const Grid g = map_.grid();
    const double tx = gridToTexel(g, p.u, w_), ty = gridToTexel(g, p.v, h_);
    if (!(tx == tx && ty == ty) || p.face < 0 || p.face >= map_.faceCount()) return;  // NaN or degenerate: nothing to fetch
    const int x = int(std::clamp(tx, 0.0, double(w_ - 1))), y = int(std::clamp(ty, 0.0, double(h_ - 1)));
    __builtin_prefetch(texel(p.face, x, y));
    __builtin_prefetch(texel(p.face, x, std::min(y + 1, h_ - 1)));
}

void EnvSampler::sample(const Vec3d& d, float* out) const { sample(d, locate(d), out); }

namespace {
constexpr int kPrefetchAhead = 8;  // lookups between a prefetch and its use
}

void EnvSampler::locateRow(int n, const Vec3d* dirs, FaceUV<double>* where) const {
    if (map_.format() == Format::LatLong) {
        detail::locateLatLongRow(n, dirs, where);
        return;
    }
    visit(map_.format(), [&](auto m) {
        for (int i = 0; i < n; ++i) where[i] = decltype(m)::toFace(dirs[i]);
    });
}

// The direct path of sampleRow for C channels (0: any count). A footprint inside the face
// is read without the border tables, in the arithmetic of footprint() and bilinear(), so
// the result is the same float; the rest (borders, seams) goes through sample(). Bilinear
// lookups of 1, 3 or 4 channels run in SIMD lanes (Tables::bilinear, simd/bilinear_row.cpp).
template <int C>
void EnvSampler::sampleRowDirect(int n, const Vec3d* dirs, const FaceUV<double>* where, float* out) const {
    const int c = C > 0 ? C : c_;
    if (C > 0 && t_->simd) {
        constexpr int kBatch = 1024;
        int rest[kBatch];
        for (int begin = 0; begin < n; begin += kBatch) {
            const int count = std::min(kBatch, n - begin);
            const int others = detail::bilinearRow(t_->bilinear, count, where + begin, out + std::ptrdiff_t(begin) * c, rest);
            for (int j = 0; j < others; ++j) {
                const int i = begin + rest[j];
                sample(dirs[i], where[i], out + std::ptrdiff_t(i) * c);
            }
        }
        return;
    }
    const double wd = w_, hd = h_, xEnd = w_ - 1, yEnd = h_ - 1;
    const bool nearest = filter_ == Filter::Nearest;
    for (int i = 0; i < n; ++i, out += c) {
        if (i + kPrefetchAhead < n) prefetch(where[i + kPrefetchAhead]);
        const FaceUV<double>& p = where[i];
        if (nearest) {
            const float* t = texel(p.face, nearestIndex(Grid::Cell, p.u, w_), nearestIndex(Grid::Cell, p.v, h_));
            for (int k = 0; k < c; ++k) out[k] = tap(t, k);
            continue;
        }
        const double tx = p.u * wd - 0.5, ty = p.v * hd - 0.5;
        if (!(tx >= 0 && tx < xEnd && ty >= 0 && ty < yEnd)) {  // also NaN
            sample(dirs[i], p, out);
            continue;
        }
        const int x0 = int(tx), y0 = int(ty);
        const double fx = float(tx - x0), fy = float(ty - y0);
        const double w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
        const float* a = texel(p.face, x0, y0);
        const float* b = a + c_;
        const float* cc = a + stride_;
        const float* d = cc + c_;
        for (int k = 0; k < c; ++k)
            out[k] = float(w00 * tap(a, k) + w10 * tap(b, k) + w01 * tap(cc, k) + w11 * tap(d, k));
    }
}

void EnvSampler::sampleRow(int n, const Vec3d* dirs, const FaceUV<double>* where, float* out) const {
    for (int i = 0; i < std::min(n, kPrefetchAhead); ++i) prefetch(where[i]);
    if (direct_) {
        switch (c_) {
            case 1: return sampleRowDirect<1>(n, dirs, where, out);
            case 3: return sampleRowDirect<3>(n, dirs, where, out);
            case 4: return sampleRowDirect<4>(n, dirs, where, out);
            default: return sampleRowDirect<0>(n, dirs, where, out);
        }
    }
    for (int i = 0; i < n; ++i, out += c_) {
        if (i + kPrefetchAhead < n) prefetch(where[i + kPrefetchAhead]);
        sample(dirs[i], where[i], out);
    }
}

void EnvSampler::sample(const Vec3d& d, const FaceUV<double>& p, float* out) const {
    if (seams_ == Seams::DiskHalves && filter_ != Filter::Nearest) {
        const double band = 1.0 / w_;
        const std::optional<Vec3d> n = safeNormalize(d);
        if (n && std::abs(n->z) < band) {
            float back[4];
            sampleHalf(paraboloid::Front, *n, out);
            sampleHalf(paraboloid::Back, *n, back);
            const float t = float((n->z + band) / (2.0 * band));  // 1 = front, 0 = back
            for (int k = 0; k < c_; ++k) out[k] = back[k] + t * (out[k] - back[k]);
            return;
        }
    }
    sampleFace(p.face, p.u, p.v, out);
}

}  // namespace envmap
