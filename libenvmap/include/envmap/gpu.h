// The GPU back-end: a headless OpenGL 4.5 core context through EGL, GPU conversion and the
// GPU specular prefilter.
//
// Nothing here loads EGL or GL until a GPU function is called: libEGL.so.1 is opened with
// dlopen on first use, so CPU work never maps a GL driver. The context is made without a
// window system: EGL_EXT_platform_device (one EGL device per GPU, the NVIDIA driver) is
// tried first, then EGL_MESA_platform_surfaceless (Mesa, llvmpipe on machines without a
// GPU). ENVMAP_EGL_PLATFORM=device|surfaceless restricts the choice.
//
// When the back-end is not built (features.h: gl = false) or no context can be made, every
// call that needs one throws Error(Unsupported) saying what is missing; gpuInfo() never throws.
// No EGL or GL type appears in this header.
#pragma once

#include "envmap/convert.h"
#include "envmap/envmap.h"
#include "envmap/export.h"
#include "envmap/ibl.h"

#include <cstdint>
#include <memory>
#include <string>

namespace envmap {

struct GpuInfo {
    bool built = false;      // the GL back-end is compiled into this build
    bool available = false;  // a context was made
    std::string reason;      // why not, when !available
    std::string platform;    // "device" (EGL_EXT_platform_device) or "surfaceless" (EGL_MESA_platform_surfaceless)
    std::string device;      // the EGL device (DRM node or software), when known
    std::string eglVendor, eglVersion;
    std::string glVendor, glRenderer, glVersion, glslVersion;
    int maxTextureSize = 0, maxArrayLayers = 0;
};

// Describes the shared context, making it on the first call. Never throws.
ENVMAP_API GpuInfo gpuInfo();
// gpuInfo().available.
ENVMAP_API bool gpuAvailable();

// Where the time of one GPU conversion went, in seconds.
struct GpuTimings {
    double prepare = 0;   // CPU side: NaN policy and the border-filled copy of the source
    double compile = 0;   // shader variants compiled by this call (0 when they were cached)
    double upload = 0;    // source texture upload, to completion
    double draw = 0;      // the full-screen passes, to completion
    double readback = 0;  // output texture to host memory
    double total = 0;     // the whole call (includes making the context if this call made it)
    int passes = 0;       // full-screen passes drawn (one per output face)
    std::int64_t nonFiniteSource = 0;
};

namespace gpu {
class Context;  // the implementation, private to the library (src/gl/context.h)
}  // namespace gpu
class GpuContext;
namespace gpu {
ENVMAP_API Context& contextOf(GpuContext& context);  // defined with the implementation
}  // namespace gpu

// A headless OpenGL 4.5 core context with its shader-variant cache. Usable from any thread;
// operations on one context are serialised. The bakers and the preview draw through it
// (through the library-internal src/gl/context.h).
class ENVMAP_API GpuContext {
public:
    // Throws Error(Unsupported) listing what each EGL platform attempt lacked.
    GpuContext();
    ~GpuContext();
    GpuContext(const GpuContext&) = delete;
    GpuContext& operator=(const GpuContext&) = delete;

    const GpuInfo& info() const;

    // The process-wide context, made on first use and kept until exit. A failure is
    // remembered: later calls throw the same Error(Unsupported) without retrying.
    static GpuContext& shared();

private:
    friend gpu::Context& gpu::contextOf(GpuContext& context);
    std::unique_ptr<gpu::Context> impl_;
};

// The GPU counterpart of convert(): same options, same output within float rounding
// (docs/gpu.md states the bounds). Every filter: nearest, bilinear, bicubic and
// area. `threads` applies to the CPU-side preparation only.
ENVMAP_API EnvMap convertGpu(GpuContext& context, const EnvMap& src, const ConvertOptions& options,
                  GpuTimings* timings = nullptr);
// Same, on GpuContext::shared().
ENVMAP_API EnvMap convertGpu(const EnvMap& src, const ConvertOptions& options, GpuTimings* timings = nullptr);

// The GPU counterpart of prefilterSpecular() for PrefilterMethod::Importance (filtered
// importance sampling, Křivánek and Colbert 2008; docs/ibl.md, GPU prefiltering): the same
// levels, roughness, alpha, samples per level, Hammersley pattern, tangent frame, lod rule and
// bias, and pyramid levels read (none under 8 x 8 faces), with EnvSampler's bilinear lookups
// done in the shader on a padded copy of the pyramid; the same chain within float rounding
// (docs/ibl.md states the measured bounds). The source cube, its pyramid and the levels of
// roughness 0 are made on the CPU (SpecularLevel::device says which levels ran where).
// PrefilterMethod::Exact is Error(Usage): the exact sum runs on the CPU only. `timings`:
// prepare = the source cube and pyramid, upload = the pyramid, sample patterns and level
// textures, draw and readback summed over the levels, passes = 6 per GPU level.
ENVMAP_API SpecularChain prefilterSpecularGpu(GpuContext& context, const EnvMap& src, const SpecularOptions& options,
                                              GpuTimings* timings = nullptr);
// Same, on GpuContext::shared().
ENVMAP_API SpecularChain prefilterSpecularGpu(const EnvMap& src, const SpecularOptions& options,
                                              GpuTimings* timings = nullptr);

}  // namespace envmap
