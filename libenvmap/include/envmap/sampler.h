// Point lookups of an environment map by direction: the reconstruction used by the CPU
// conversion, the bakers' background and the CPU preview.
//
// Bilinear reconstruction is continuous over the whole sphere. Texels a bilinear footprint
// needs beyond a face's edge or a disk's rim come from tables built once (O(perimeter), not
// O(texels)):
//   cube, eac  the adjacent face's texel holding the texel centre extrapolated past the edge
//              (Mapping::extendedPoint; as OpenGL's seamless cube filtering reads it); each
//              corner is the mean of the three texels that meet there.
//   lat-long   the wrapped column across the seam; over a pole, the first (last) row half a
//              turn around.
//   paraboloid guard texels outside each disk hold the other half's reconstruction at the
//              mapping's continuation (mapping/paraboloid.h), and lookups within one rim texel
//              of the seam (|z| < 1/N) blend the two halves linearly in z, so the result is
//              continuous across z = 0.
//   sphere     guard texels hold the reconstruction at the same azimuth just inside the rim;
//              within the outermost texel ring the result blends linearly (in radius) to the
//              mean of that ring, the value at the singular direction -Z, so it is continuous
//              there too. That ring covers a cone of about 4/sqrt(N) radians around -Z.
//   octahedral the square folded onto itself (mapping/common.h, foldOctahedralSquare): the
//              texels beyond an edge are the edge's own texels mirrored about its middle, and
//              beyond a corner the opposite corner's, so the reconstruction is the same from
//              both sides of every fold and at the point where the four corners meet. The
//              node grid puts texel centres on the folds: its footprints stay inside.
// Nearest lookups use the same tables but no blends. Bicubic is Catmull-Rom over 4x4 texels
// (tables two texels deep), with its result clamped to the range of the central 2x2 texels
// so that HDR edges (a sun) do not ring into negative or overshooting values.
#pragma once

#include "envmap/envmap.h"
#include "envmap/export.h"
#include "envmap/filter.h"

#include <cmath>
#include <memory>
#include <vector>

namespace envmap {

class ENVMAP_API EnvSampler {
public:
    // `map` must outlive the sampler. Filter::Area and Bicubic are not point filters:
    // they are rejected here (Error(Usage)).
    // With `repairNonFinite`, NaN and Inf texels read as 0 (NanPolicy::Repair applied per tap,
    // so no pass over the whole source is needed).
    EnvSampler(const EnvMap& map, Filter filter, bool repairNonFinite = false);
    ~EnvSampler();
    EnvSampler(const EnvSampler&) = delete;
    EnvSampler& operator=(const EnvSampler&) = delete;

    // Writes map.channels() floats for direction d (need not be normalised).
    void sample(const Vec3d& d, float* out) const;
    // The two halves of sample(d), for callers that look ahead: where d falls in the map,
    // and the lookup given that place (p = locate(d)). prefetch(p) is a hint with no result:
    // it asks the cache for the rows the lookup at p will read. A conversion locates a whole
    // row and prefetches a few texels ahead, so that lookups into a source larger than the
    // cache wait for memory less (bench/results/throughput.md, scaling checks).
    FaceUV<double> locate(const Vec3d& d) const;
    void sample(const Vec3d& d, const FaceUV<double>& p, float* out) const;
    void prefetch(const FaceUV<double>& p) const;
    // locate() and sample() for n directions at once (out receives n * channels floats),
    // with the results of the one-at-a-time calls. Lat-long places are computed in SIMD
    // lanes; bilinear and nearest lookups whose texels lie inside one face of a cube or
    // lat-long map (cell grid) read them directly, and texel rows are prefetched a few
    // lookups ahead. The point conversion runs on these.
    void locateRow(int n, const Vec3d* dirs, FaceUV<double>* where) const;
    void sampleRow(int n, const Vec3d* dirs, const FaceUV<double>* where, float* out) const;
    // Same, at a known (face, u, v) of the map.
    void sampleFace(int face, double u, double v, float* out) const;

    // The texel value at integer texel coordinates, x in [-2, w+1], y in [-2, h+1].
    const float* fetch(int face, int x, int y) const;

    const EnvMap& map() const { return map_; }
    Filter filter() const { return filter_; }

private:
    void buildCubeBorders();
    void buildGuards();
    const float* border(int face, int x, int y) const;
    std::size_t borderSlot(int face, int x, int y) const;
    const float* guard(int face, int x, int y) const;
    bool inside(int x, int y) const;  // a disk format's texel inside the disk
    // Bilinear over texels inside the disk only (weights renormalised); used to fill guards.
    void interiorBilinear(int face, double u, double v, float* out) const;
    void bilinear(int face, double u, double v, float* out) const;
    void bicubic(int face, double u, double v, float* out) const;
    void interpolate(int face, double u, double v, float* out) const;
    void sampleHalf(int half, const Vec3d& n, float* out) const;
    template <int C> void sampleRowDirect(int n, const Vec3d* dirs, const FaceUV<double>* where, float* out) const;

    const float* texel(int face, int x, int y) const {
        return base_[face] + std::ptrdiff_t(y) * stride_ + std::ptrdiff_t(x) * c_;
    }
    float tap(const float* t, int k) const { return repair_ && !std::isfinite(t[k]) ? 0.0f : t[k]; }

    const EnvMap& map_;
    Filter filter_;
    Seams seams_;  // the format's continuity rule
    bool repair_ = false;
    bool direct_ = false;  // sampleRow may read interior footprints directly
    int w_ = 0, h_ = 0, c_ = 0;
    const float* base_[6] = {};
    std::ptrdiff_t stride_ = 0;
    // The border, guard and rim tables (sampler.cpp), built once per source: O(perimeter).
    struct Tables;
    std::unique_ptr<Tables> t_;
};

}  // namespace envmap
