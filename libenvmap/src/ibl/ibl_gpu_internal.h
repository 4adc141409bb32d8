// The GPU specular chain's internal entry (src/ibl/specular_gl.cpp), for the tests: the
// public prefilterSpecularGpu (gpu.h) reads the pyramid through the padded lookup; the
// seamless cube map lookup is kept to measure what the texture unit's own cube filtering
// would change (docs/ibl.md, GPU prefiltering). Only in builds with the GL back-end.
#pragma once

#include "envmap/gpu.h"
#include "envmap/ibl.h"

#include <cstdint>

namespace envmap::ibl {

enum class PyramidLookup : std::uint8_t {
    Padded,        // texelFetch of faces grown by EnvSampler::fetch, float weights: EnvSampler's lookup
    SeamlessCube,  // a cube map texture's mip levels, textureLod, GL_TEXTURE_CUBE_MAP_SEAMLESS
};

SpecularChain prefilterSpecularGpu(GpuContext& context, const EnvMap& src, const SpecularOptions& options,
                                   PyramidLookup lookup, GpuTimings* timings);

}  // namespace envmap::ibl
