// The GPU API when the GL back-end is not built: every entry point says so.
#ifndef ENVMAP_HAS_GL

#include "envmap/error.h"
#include "envmap/gpu.h"

namespace envmap {

namespace {
[[noreturn]] void notBuilt() {
    throw Error(Error::Kind::Unsupported,
                "GPU: this build has no OpenGL back-end (EGL/OpenGL headers were not found at configure time; "
                "install libegl-dev and libgl-dev and reconfigure)");
}
}  // namespace

namespace gpu {
class Context {};
}  // namespace gpu

GpuInfo gpuInfo() {
    GpuInfo i;
    i.reason = "this build has no OpenGL back-end";
    return i;
}
bool gpuAvailable() { return false; }

GpuContext::GpuContext() { notBuilt(); }
GpuContext::~GpuContext() = default;
const GpuInfo& GpuContext::info() const { notBuilt(); }
GpuContext& GpuContext::shared() { notBuilt(); }

EnvMap convertGpu(GpuContext&, const EnvMap&, const ConvertOptions&, GpuTimings*) { notBuilt(); }
EnvMap convertGpu(const EnvMap&, const ConvertOptions&, GpuTimings*) { notBuilt(); }
SpecularChain prefilterSpecularGpu(GpuContext&, const EnvMap&, const SpecularOptions&, GpuTimings*) { notBuilt(); }
SpecularChain prefilterSpecularGpu(const EnvMap&, const SpecularOptions&, GpuTimings*) { notBuilt(); }

}  // namespace envmap

#endif  // ENVMAP_HAS_GL
