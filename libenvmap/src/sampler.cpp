#include "envmap/sampler.h"

#include "envmap/error.h"
#include "envmap/mapping/cube.h"
#include "envmap/mapping/latlong.h"
#include "envmap/mapping/paraboloid.h"
#include "envmap/mapping/sphere.h"

#include <algorithm>
#include <cmath>

namespace envmap {

namespace {

int nearestIndex(Grid g, double u, int n) {
    if (g == Grid::Cell) return std::clamp(int(std::floor(u * n)), 0, n - 1);
    return n > 1 ? std::clamp(int(std::lround(u * (n - 1))), 0, n - 1) : 0;
}

bool isDisk(Format f) { return f == Format::Sphere || f == Format::Paraboloid; }

}  // namespace

EnvSampler::EnvSampler(const EnvMap& map, Filter filter) : map_(map), filter_(filter) {
    if (filter != Filter::Nearest && filter != Filter::Bilinear)
        throw Error(Error::Kind::Usage, "EnvSampler: filter '" + std::string(toString(filter)) +
                                            "' is not a point filter (use nearest or bilinear)");
    if (map.empty()) throw Error(Error::Kind::Usage, "EnvSampler: the map is empty");
    w_ = map.faceWidth();
    h_ = map.faceHeight();
    c_ = map.channels();
    if (isDisk(map.format())) {
        spanFirst_.assign(h_, 0);
        spanLast_.assign(h_, -1);
        for (int y = 0; y < h_; ++y) {
            for (int x = 0; x < w_; ++x)
                if (map.texelInDomain(0, x, y)) { spanFirst_[y] = x; break; }
            for (int x = w_ - 1; x >= 0; --x)
                if (map.texelInDomain(0, x, y)) { spanLast_[y] = x; break; }
        }
    }
    if (map.format() == Format::Cube && map.grid() == Grid::Cell) buildBorders();
}

// Cube faces (cell grid): the texel beyond an edge is the neighbouring face's texel that
// contains the extrapolated texel centre (the face plane continued by half a texel and
// projected onto the neighbour). Corners take the mean of the three texels that meet.
void EnvSampler::buildBorders() {
    borderStride_ = 2 * (w_ + 2) + 2 * h_;
    borders_.assign(std::size_t(6) * borderStride_ * c_, 0.0f);
    auto slot = [&](int face, int x, int y) -> float* {
        int s;
        if (y < 0) s = x + 1;
        else if (y >= h_) s = (w_ + 2) + x + 1;
        else if (x < 0) s = 2 * (w_ + 2) + y;
        else s = 2 * (w_ + 2) + h_ + y;
        return borders_.data() + (std::size_t(face) * borderStride_ + s) * c_;
    };
    auto neighbour = [&](int face, int x, int y) -> const float* {
        const double u = (x + 0.5) / w_, v = (y + 0.5) / h_;
        const FaceUV<double> p = cube::toFace(cube::toCubePoint(face, u, v));
        return map_.face(p.face).at(nearestIndex(Grid::Cell, p.u, w_), nearestIndex(Grid::Cell, p.v, h_));
    };
    for (int f = 0; f < 6; ++f) {
        for (int x = 0; x < w_; ++x) {
            std::copy_n(neighbour(f, x, -1), c_, slot(f, x, -1));
            std::copy_n(neighbour(f, x, h_), c_, slot(f, x, h_));
        }
        for (int y = 0; y < h_; ++y) {
            std::copy_n(neighbour(f, -1, y), c_, slot(f, -1, y));
            std::copy_n(neighbour(f, w_, y), c_, slot(f, w_, y));
        }
        const int cx[2] = {-1, w_}, cy[2] = {-1, h_};
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j) {
                const int ex = std::clamp(cx[i], 0, w_ - 1), ey = std::clamp(cy[j], 0, h_ - 1);
                const float* a = map_.face(f).at(ex, ey);
                const float* b = slot(f, cx[i], ey);
                const float* c = slot(f, ex, cy[j]);
                float* out = slot(f, cx[i], cy[j]);
                for (int k = 0; k < c_; ++k) out[k] = (a[k] + b[k] + c[k]) / 3.0f;
            }
    }
}

const float* EnvSampler::guardTexel(int face, int x, int y) const {
    const Grid g = map_.grid();
    const double u = gridCentre<double>(g, x, w_), v = gridCentre<double>(g, y, h_);
    if (map_.format() == Format::Paraboloid) {
        // The continuation of the mapping lands strictly inside the other half's disk
        // (radius 1/rho < 1), so one nearest lookup there is real data.
        const FaceUV<double> p = paraboloid::toFace(paraboloid::toDirection(face, u, v));
        int px = nearestIndex(g, p.u, w_), py = nearestIndex(g, p.v, h_);
        if (spanLast_[py] >= spanFirst_[py]) px = std::clamp(px, spanFirst_[py], spanLast_[py]);
        return map_.face(p.face).at(px, py);
    }
    // Sphere map: the nearest texel inside the disk along the same radius.
    const Vec2d p = sphere::toDisk(u, v);
    const double rho = std::sqrt(p.x * p.x + p.y * p.y);
    for (double r = 1.0 - 0.5 / w_; r > 0.0; r -= 0.5 / w_) {
        const Vec2d q = rho > 0 ? p * (r / rho) : Vec2d(0.0);
        const int px = nearestIndex(g, (q.x + 1.0) * 0.5, w_), py = nearestIndex(g, (1.0 - q.y) * 0.5, h_);
        if (px >= spanFirst_[py] && px <= spanLast_[py]) return map_.face(face).at(px, py);
    }
    return map_.face(face).at(w_ / 2, h_ / 2);
}

const float* EnvSampler::border(int face, int x, int y) const {
    const Format f = map_.format();
    const Grid g = map_.grid();
    if (f == Format::Cube && g == Grid::Cell) {
        int s;
        if (y < 0) s = x + 1;
        else if (y >= h_) s = (w_ + 2) + x + 1;
        else if (x < 0) s = 2 * (w_ + 2) + y;
        else s = 2 * (w_ + 2) + h_ + y;
        return borders_.data() + (std::size_t(face) * borderStride_ + s) * c_;
    }
    if (f == Format::LatLong && g == Grid::Cell) {
        // Over a pole: the same row, half a turn around. Across the seam: wrap.
        if (y < 0) { y = 0; x += w_ / 2; }
        else if (y >= h_) { y = h_ - 1; x += w_ / 2; }
        x = ((x % w_) + w_) % w_;
        return map_.face(0).at(x, y);
    }
    // Node grids keep their boundary texels on the boundary: clamp. Disk formats: clamp,
    // then the guard value if the clamped texel is outside the disk.
    x = std::clamp(x, 0, w_ - 1);
    y = std::clamp(y, 0, h_ - 1);
    if (isDisk(f) && (x < spanFirst_[y] || x > spanLast_[y])) return guardTexel(face, x, y);
    return map_.face(face).at(x, y);
}

const float* EnvSampler::fetch(int face, int x, int y) const {
    if (x >= 0 && x < w_ && y >= 0 && y < h_) {
        if (!spanFirst_.empty() && (x < spanFirst_[y] || x > spanLast_[y])) return guardTexel(face, x, y);
        return map_.face(face).at(x, y);
    }
    return border(face, x, y);
}

void EnvSampler::sampleFace(int face, double u, double v, float* out) const {
    const Grid g = map_.grid();
    if (filter_ == Filter::Nearest) {
        const float* t = fetch(face, nearestIndex(g, u, w_), nearestIndex(g, v, h_));
        std::copy_n(t, c_, out);
        return;
    }
    double tx = gridToTexel(g, u, w_), ty = gridToTexel(g, v, h_);
    int x0 = int(std::floor(tx)), y0 = int(std::floor(ty));
    if (g == Grid::Node) {  // texel centres span [0, n-1]: stay inside
        x0 = std::clamp(x0, 0, std::max(0, w_ - 2));
        y0 = std::clamp(y0, 0, std::max(0, h_ - 2));
    } else {  // cell grids: one border texel on each side
        x0 = std::clamp(x0, -1, w_ - 1);
        y0 = std::clamp(y0, -1, h_ - 1);
    }
    const float fx = float(std::clamp(tx - x0, 0.0, 1.0)), fy = float(std::clamp(ty - y0, 0.0, 1.0));
    const int x1 = std::min(x0 + 1, g == Grid::Node ? w_ - 1 : w_);
    const int y1 = std::min(y0 + 1, g == Grid::Node ? h_ - 1 : h_);
    const float* a = fetch(face, x0, y0);
    const float* b = fetch(face, x1, y0);
    const float* c = fetch(face, x0, y1);
    const float* d = fetch(face, x1, y1);
    const float w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
    for (int k = 0; k < c_; ++k) out[k] = w00 * a[k] + w10 * b[k] + w01 * c[k] + w11 * d[k];
}

void EnvSampler::sample(const Vec3d& d, float* out) const {
    const FaceUV<double> p = directionToFace(map_.format(), d);
    sampleFace(p.face, p.u, p.v, out);
}

}  // namespace envmap
