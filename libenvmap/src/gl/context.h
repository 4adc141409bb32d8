// GpuContext's implementation (gpu::Context), for the library's GPU code (conversion, raster
// baker, preview): the EGL display and context, a scope that makes it current, and the
// shader-variant cache. GL functions through gl() of "gl/gl_api.h". The public header
// envmap/gpu.h only forward-declares it; gpu::contextOf(GpuContext&) reaches it.
#pragma once

#include "envmap/gpu.h"
#include "gl/gl_api.h"
#include "gl/resources.h"
#include "gl/shader.h"

#include <chrono>
#include <map>
#include <mutex>
#include <string>

namespace envmap::gpu {

class Context {
public:
    Context();  // throws Error(Unsupported)
    ~Context();

    // Locks the context and makes it current on this thread for the scope's lifetime;
    // restores whatever was current before. Nested scopes on one thread are fine.
    class Current {
    public:
        explicit Current(Context& impl);
        ~Current();
        Current(const Current&) = delete;
        Current& operator=(const Current&) = delete;

    private:
        Context& impl_;
        std::unique_lock<std::recursive_mutex> lock_;
        bool outer_ = false;
        EGLDisplay prevDisplay_ = EGL_NO_DISPLAY;
        EGLContext prevContext_ = EGL_NO_CONTEXT;
        EGLSurface prevDraw_ = EGL_NO_SURFACE, prevRead_ = EGL_NO_SURFACE;
    };

    // The program for a variant, compiled on first request (inside a Current scope).
    // `compileSeconds`, if given, is increased by the time spent compiling.
    GLuint program(const ProgramDesc& desc, double* compileSeconds = nullptr);

    // A vertex array with no attributes, for full-screen triangles drawn from gl_VertexID.
    GLuint emptyVertexArray();

    const GpuInfo& info() const { return info_; }

private:
    GpuInfo info_;
    EGLDisplay display_ = EGL_NO_DISPLAY;
    EGLContext context_ = EGL_NO_CONTEXT;
    std::recursive_mutex mutex_;
    int depth_ = 0;
    std::map<std::string, Program> programs_;
    VertexArray emptyVao_;
};

// The entry points on GpuContext::shared(): run(context, timings) on the shared context, with
// timings->total counted from this call (the shared context's creation included).
template <class Run> auto onSharedContext(GpuTimings* timings, Run&& run) {
    const auto t0 = std::chrono::steady_clock::now();
    GpuTimings t;
    auto result = run(GpuContext::shared(), &t);
    t.total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (timings) *timings = t;
    return result;
}

}  // namespace envmap::gpu
