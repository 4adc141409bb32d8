// Headless EGL context creation (EGL 1.5 + EGL_EXT_platform_base):
//   1. EGL_EXT_platform_device: eglQueryDevicesEXT, one display per device (NVIDIA, Mesa DRM).
//   2. EGL_MESA_platform_surfaceless: Mesa without any window system (llvmpipe here).
// On each display: OpenGL API, a 4.5 core context, made current with no surface
// (EGL_KHR_surfaceless_context); all rendering goes to framebuffer objects.
#include "gl/context.h"

#include "envmap/error.h"

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace envmap {

namespace {

using gpu::egl;
using gpu::gl;
using gpu::hasExtension;

std::string str(const char* s) { return s ? s : ""; }

struct Attempt {
    std::string name;  // for messages: "device 0 (/dev/dri/card0)", "surfaceless"
    std::string platform, device;
    EGLDisplay display;
};

// Tries one display; on success fills `info` and returns the context, else appends why to `why`.
EGLContext tryDisplay(const Attempt& a, GpuInfo& info, std::string& why) {
    const gpu::EglApi& e = egl();
    auto fail = [&](const std::string& what) {
        why += "\n  " + a.name + ": " + what;
        return EGL_NO_CONTEXT;
    };
    if (a.display == EGL_NO_DISPLAY) return fail(std::string("no display (") + gpu::eglErrorName(e.GetError()) + ")");
    EGLint major = 0, minor = 0;
    if (!e.Initialize(a.display, &major, &minor))
        return fail(std::string("eglInitialize failed (") + gpu::eglErrorName(e.GetError()) + ")");
    if (major < 1 || (major == 1 && minor < 4)) return fail("EGL " + std::to_string(major) + "." + std::to_string(minor) + " is older than 1.4");
    const char* ext = e.QueryString(a.display, EGL_EXTENSIONS);
    if (!hasExtension(ext, "EGL_KHR_surfaceless_context")) return fail("no EGL_KHR_surfaceless_context");
    if (!(major > 1 || minor >= 5) && !hasExtension(ext, "EGL_KHR_create_context"))
        return fail("no EGL_KHR_create_context (needed for a 4.5 core context)");
    if (!e.BindAPI(EGL_OPENGL_API)) return fail("the display offers no desktop OpenGL (eglBindAPI)");
    EGLConfig config = EGL_NO_CONFIG_KHR;
    if (!hasExtension(ext, "EGL_KHR_no_config_context")) {
        const EGLint attrs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
        EGLint n = 0;
        if (!e.ChooseConfig(a.display, attrs, &config, 1, &n) || n < 1) return fail("no EGL config for OpenGL");
    }
    const EGLint ctxAttrs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    EGLContext ctx = e.CreateContext(a.display, config, EGL_NO_CONTEXT, ctxAttrs);
    if (ctx == EGL_NO_CONTEXT)
        return fail(std::string("no OpenGL 4.5 core context (") + gpu::eglErrorName(e.GetError()) + ")");
    if (!e.MakeCurrent(a.display, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
        const EGLint err = e.GetError();
        e.DestroyContext(a.display, ctx);
        return fail(std::string("eglMakeCurrent failed (") + gpu::eglErrorName(err) + ")");
    }
    info.platform = a.platform;
    info.device = a.device;
    info.eglVendor = str(e.QueryString(a.display, EGL_VENDOR));
    info.eglVersion = str(e.QueryString(a.display, EGL_VERSION));
    return ctx;
}

// ENVMAP_EGL_PLATFORM: "" (try both), "device" or "surfaceless".
std::string platformChoice() {
    const std::string only = str(std::getenv("ENVMAP_EGL_PLATFORM"));
    if (!only.empty() && only != "device" && only != "surfaceless")
        throw Error(Error::Kind::Usage, "ENVMAP_EGL_PLATFORM must be 'device' or 'surfaceless', not '" + only + "'");
    return only;
}

// 1. EGL_EXT_platform_device: one display per EGL device.
void addDeviceDisplays(const char* client, std::vector<Attempt>& attempts, std::string& why) {
    const gpu::EglApi& e = egl();
    if (!hasExtension(client, "EGL_EXT_platform_device") || !e.QueryDevicesEXT) {
        why += "\n  libEGL has no EGL_EXT_platform_device";
        return;
    }
    EGLDeviceEXT devices[16];
    EGLint n = 0;
    if (!e.QueryDevicesEXT(16, devices, &n) || n <= 0) {
        why += "\n  EGL_EXT_platform_device: no EGL devices";
        return;
    }
    for (EGLint i = 0; i < n; ++i) {
        Attempt a;
        a.platform = "device";
        const char* dext = e.QueryDeviceStringEXT ? e.QueryDeviceStringEXT(devices[i], EGL_EXTENSIONS) : nullptr;
        if (hasExtension(dext, "EGL_EXT_device_drm"))
            a.device = str(e.QueryDeviceStringEXT(devices[i], EGL_DRM_DEVICE_FILE_EXT));
        else if (hasExtension(dext, "EGL_MESA_device_software"))
            a.device = "software";
        a.name = "EGL device " + std::to_string(i) + (a.device.empty() ? "" : " (" + a.device + ")");
        a.display = e.GetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        attempts.push_back(a);
    }
}

// 2. EGL_MESA_platform_surfaceless: Mesa's display without a window system.
void addSurfacelessDisplay(const char* client, std::vector<Attempt>& attempts, std::string& why) {
    if (!hasExtension(client, "EGL_MESA_platform_surfaceless")) {
        why += "\n  libEGL has no EGL_MESA_platform_surfaceless";
        return;
    }
    Attempt a;
    a.platform = "surfaceless";
    a.name = "EGL_MESA_platform_surfaceless";
    a.display = egl().GetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    attempts.push_back(a);
}

// The headless displays to try, in order; what is missing is appended to `why`.
std::vector<Attempt> headlessDisplays(const char* client, const std::string& only, std::string& why) {
    std::vector<Attempt> attempts;
    if (!egl().GetPlatformDisplayEXT || !hasExtension(client, "EGL_EXT_platform_base")) {
        why += "\n  libEGL has no EGL_EXT_platform_base (needed for a headless display)";
        return attempts;
    }
    if (only != "surfaceless") addDeviceDisplays(client, attempts, why);
    if (only != "device") addSurfacelessDisplay(client, attempts, why);
    return attempts;
}

// What was current on this thread, so that making our context does not disturb the caller.
struct PreviousCurrent {
    EGLDisplay display;
    EGLContext context;
    EGLSurface draw, read;

    static PreviousCurrent get() {
        const gpu::EglApi& e = egl();
        PreviousCurrent p;
        p.display = e.GetCurrentDisplay();
        p.context = e.GetCurrentContext();
        p.draw = e.GetCurrentSurface(EGL_DRAW);
        p.read = e.GetCurrentSurface(EGL_READ);
        return p;
    }
    // Makes it current again; if there was none, makes nothing current on `ours`.
    void restore(EGLDisplay ours) const {
        const gpu::EglApi& e = egl();
        if (context != EGL_NO_CONTEXT) e.MakeCurrent(display, draw, read, context);
        else e.MakeCurrent(ours, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    }
};

void releaseContext(EGLDisplay display, EGLContext ctx) {
    const gpu::EglApi& e = egl();
    e.MakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    e.DestroyContext(display, ctx);
}

// The context `ctx` made on a.display is current: checks what it really is, fills the GL part
// of `info` and sets the state the library relies on. Below 4.5 it is destroyed, why is
// appended and the result is false; on an error it is destroyed and the error rethrown.
bool setUpCurrent(const Attempt& a, EGLContext ctx, GpuInfo& info, gpu::VertexArray& emptyVao, std::string& why) {
    try {
        const gpu::GlApi& g = gl();
        GLint maj = 0, min = 0;
        g.GetIntegerv(GL_MAJOR_VERSION, &maj);
        g.GetIntegerv(GL_MINOR_VERSION, &min);
        if (maj < 4 || (maj == 4 && min < 5)) {
            why += "\n  " + a.name + ": OpenGL " + std::to_string(maj) + "." + std::to_string(min) + " < 4.5";
            releaseContext(a.display, ctx);
            return false;
        }
        auto s = [&](GLenum n) { return str(reinterpret_cast<const char*>(g.GetString(n))); };
        info.glVendor = s(GL_VENDOR);
        info.glRenderer = s(GL_RENDERER);
        info.glVersion = s(GL_VERSION);
        info.glslVersion = s(GL_SHADING_LANGUAGE_VERSION);
        g.GetIntegerv(GL_MAX_TEXTURE_SIZE, &info.maxTextureSize);
        g.GetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &info.maxArrayLayers);
        g.Enable(GL_TEXTURE_CUBE_MAP_SEAMLESS);  // for the samplerCube users (preview)
        g.PixelStorei(GL_PACK_ALIGNMENT, 1);
        g.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
        emptyVao = gpu::makeVertexArray();
        gpu::checkGl("context set-up");
    } catch (...) {
        emptyVao = {};
        releaseContext(a.display, ctx);
        throw;
    }
    return true;
}

}  // namespace

gpu::Context::Context() {
    info_.built = true;
    const char* client = egl().QueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    const std::string only = platformChoice();
    std::string why;
    const std::vector<Attempt> attempts = headlessDisplays(client, only, why);
    const PreviousCurrent previous = PreviousCurrent::get();
    for (const Attempt& a : attempts) {
        GpuInfo info = info_;
        EGLContext ctx = tryDisplay(a, info, why);
        if (ctx == EGL_NO_CONTEXT || !setUpCurrent(a, ctx, info, emptyVao_, why)) continue;
        info.available = true;
        info_ = info;
        display_ = a.display;
        context_ = ctx;
        previous.restore(display_);
        return;
    }
    // Displays are left initialised: EGL displays are per-process singletons that another
    // context may share, and eglTerminate would invalidate it.
    throw Error(Error::Kind::Unsupported, "GPU: no headless OpenGL 4.5 context could be made:" + why);
}

gpu::Context::~Context() {
    const gpu::EglApi& e = egl();
    {
        Current c(*this);
        programs_.clear();
        emptyVao_.reset();
    }
    e.DestroyContext(display_, context_);
}

gpu::Context::Current::Current(Context& impl) : impl_(impl), lock_(impl.mutex_) {
    if (impl_.depth_++ > 0) return;
    outer_ = true;
    const gpu::EglApi& e = egl();
    prevDisplay_ = e.GetCurrentDisplay();
    prevContext_ = e.GetCurrentContext();
    prevDraw_ = e.GetCurrentSurface(EGL_DRAW);
    prevRead_ = e.GetCurrentSurface(EGL_READ);
    if (prevContext_ == impl_.context_) return;
    if (!e.MakeCurrent(impl_.display_, EGL_NO_SURFACE, EGL_NO_SURFACE, impl_.context_)) {
        --impl_.depth_;
        throw Error(Error::Kind::Unsupported,
                    std::string("GPU: eglMakeCurrent failed (") + gpu::eglErrorName(e.GetError()) + ")");
    }
}

gpu::Context::Current::~Current() {
    --impl_.depth_;
    if (!outer_ || prevContext_ == impl_.context_) return;
    const gpu::EglApi& e = egl();
    if (prevContext_ != EGL_NO_CONTEXT) e.MakeCurrent(prevDisplay_, prevDraw_, prevRead_, prevContext_);
    else e.MakeCurrent(impl_.display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

GLuint gpu::Context::program(const gpu::ProgramDesc& desc, double* compileSeconds) {
    Current c(*this);
    const std::string key = desc.key();
    auto it = programs_.find(key);
    if (it != programs_.end()) return it->second.id();
    const auto t0 = std::chrono::steady_clock::now();
    gpu::Program p = gpu::buildProgram(desc);
    if (compileSeconds) *compileSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const GLuint id = p.id();
    programs_.emplace(key, std::move(p));
    return id;
}

GLuint gpu::Context::emptyVertexArray() { return emptyVao_.id(); }

// --- public API ---

GpuContext::GpuContext() : impl_(std::make_unique<gpu::Context>()) {}
gpu::Context& gpu::contextOf(GpuContext& c) { return *c.impl_; }
GpuContext::~GpuContext() = default;
const GpuInfo& GpuContext::info() const { return impl_->info(); }

GpuContext& GpuContext::shared() {
    static std::mutex m;
    static GpuContext* ctx = nullptr;  // never destroyed: drivers may be gone by static destruction
    static std::string failure;
    static Error::Kind failureKind = Error::Kind::Unsupported;
    std::lock_guard<std::mutex> lock(m);
    if (ctx) return *ctx;
    if (!failure.empty()) throw Error(failureKind, failure);
    try {
        ctx = new GpuContext();
    } catch (const Error& err) {
        failure = err.what();
        failureKind = err.kind();
        throw;
    }
    return *ctx;
}

GpuInfo gpuInfo() {
    try {
        return GpuContext::shared().info();
    } catch (const std::exception& err) {
        GpuInfo i;
        i.built = true;
        i.reason = err.what();
        return i;
    }
}

bool gpuAvailable() { return gpuInfo().available; }

}  // namespace envmap
