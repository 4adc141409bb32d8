// The CPU conversion kernels (internal): what convert() hands every kernel, and the
// kernels themselves, one per family of filters.
//   cpu.cpp   nearest, bilinear and bicubic: a point lookup per output texel centre
//   area.cpp  area: the solid-angle-weighted mean over each output texel's footprint
#pragma once

#include "envmap/convert.h"
#include "envmap/sampler.h"

#include <atomic>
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

// Fills every row of job.dst in parallel; `rowsDone(n)` is called after each chunk of n rows
// (from worker threads) and returns false to cancel.
using RowsDone = std::function<bool(std::int64_t rows, int worker)>;
void convertPoint(const ConvertJob& job, const RowsDone& rowsDone, const std::function<bool()>& cancelled);
void convertArea(const ConvertJob& job, const RowsDone& rowsDone, const std::function<bool()>& cancelled);

}  // namespace envmap::detail
