// The CPU conversion kernels (internal): what convert() hands every kernel, and the
// kernels themselves, one per family of filters.
//   cpu.cpp   nearest, bilinear and bicubic: a point lookup per output texel centre
//   area.cpp  area: the solid-angle-weighted mean over each output texel's footprint
//             (footprint integral, or conservative remapping for reductions)
#pragma once

#include "envmap/convert.h"
#include "envmap/sampler.h"

#include <functional>
#include <cstdint>

namespace envmap::detail {

struct ConvertJob {
    const EnvMap& source;
    const EnvSampler& sampler;  // bilinear for the area filter: it integrates that reconstruction
    EnvMap& dst;
    const ConvertOptions& options;
    Mat3d toSource;             // the inverse rotation
    bool rotate = false;

    Vec3d sourceDirection(const Vec3d& d) const { return rotate ? toSource * d : d; }
};

// A kernel fills the output rows [begin, end) (faces stacked: row r is face r / height, row
// r % height). convert() runs it over all rows in parallel and reports progress; a kernel is
// made once per conversion, so what it precomputes is shared by every chunk.
using RowRange = std::function<void(std::int64_t begin, std::int64_t end)>;
RowRange pointKernel(const ConvertJob& job);
// The source's texels copied (a conversion to its own format, size and grid without rotation),
// non-finite values read as 0 under NanPolicy::Repair; a disk format's rows with texels outside
// the disk are first filled by `outside` (the filter's kernel), then their texels inside it copied.
RowRange copyKernel(const ConvertJob& job, RowRange outside);
// `remap` false: the footprint integral for every texel (area.cpp), as the GPU computes it.
RowRange areaKernel(const ConvertJob& job, bool remap = true);

// Outside::Alpha, after the conversion on either device (coverage.cpp): `map` of a disk format
// with an alpha channel of each texel's coverage of the disk (the map's own alpha multiplied by
// it, or a channel added); zero colour where the coverage is 0. Maps of other formats as given.
EnvMap withCoverageAlpha(const EnvMap& map);
// The exact fraction of texel (x, y) of a disk format's n x n face on `grid` inside the disk.
double diskCoverage(Grid grid, int n, int x, int y);

// convert() with the area filter's choice between its two methods made by `remap` (true: as
// convert() does), so that the tests can compare them.
EnvMap convertArea(const EnvMap& src, const ConvertOptions& o, bool remap, ConvertStats* stats = nullptr);

}  // namespace envmap::detail
