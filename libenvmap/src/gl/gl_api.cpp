#include "gl/gl_api.h"

#include "envmap/error.h"

#include <dlfcn.h>

#include <cstring>
#include <mutex>
#include <string>

namespace envmap::gpu {

namespace {

EglApi gEgl;
GlApi gGl;

template <class F> void sym(void* lib, F& f, const char* name) { f = reinterpret_cast<F>(dlsym(lib, name)); }

}  // namespace

const EglApi& egl() {
    static std::once_flag once;
    static std::string failure;
    std::call_once(once, [] {
        // Deliberately never dlclose()d: drivers register atexit handlers and TLS.
        void* lib = dlopen("libEGL.so.1", RTLD_NOW | RTLD_LOCAL);
        if (!lib) {
            const char* e = dlerror();
            failure = std::string("cannot load libEGL.so.1 (") + (e ? e : "unknown dlopen error") +
                      "); install an EGL driver (Mesa's libegl1 + libegl-mesa0, or the NVIDIA driver)";
            return;
        }
        sym(lib, gEgl.GetProcAddress, "eglGetProcAddress");
        sym(lib, gEgl.GetError, "eglGetError");
        sym(lib, gEgl.QueryString, "eglQueryString");
        sym(lib, gEgl.Initialize, "eglInitialize");
        sym(lib, gEgl.Terminate, "eglTerminate");
        sym(lib, gEgl.BindAPI, "eglBindAPI");
        sym(lib, gEgl.ChooseConfig, "eglChooseConfig");
        sym(lib, gEgl.CreateContext, "eglCreateContext");
        sym(lib, gEgl.DestroyContext, "eglDestroyContext");
        sym(lib, gEgl.MakeCurrent, "eglMakeCurrent");
        sym(lib, gEgl.GetCurrentContext, "eglGetCurrentContext");
        sym(lib, gEgl.GetCurrentDisplay, "eglGetCurrentDisplay");
        sym(lib, gEgl.GetCurrentSurface, "eglGetCurrentSurface");
        if (!gEgl.GetProcAddress || !gEgl.GetError || !gEgl.QueryString || !gEgl.Initialize || !gEgl.BindAPI ||
            !gEgl.ChooseConfig || !gEgl.CreateContext || !gEgl.DestroyContext || !gEgl.MakeCurrent ||
            !gEgl.GetCurrentContext || !gEgl.GetCurrentDisplay || !gEgl.GetCurrentSurface) {
            failure = "libEGL.so.1 lacks EGL 1.4 core functions";
            return;
        }
        gEgl.GetPlatformDisplayEXT =
            reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(gEgl.GetProcAddress("eglGetPlatformDisplayEXT"));
        gEgl.QueryDevicesEXT = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(gEgl.GetProcAddress("eglQueryDevicesEXT"));
        gEgl.QueryDeviceStringEXT =
            reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(gEgl.GetProcAddress("eglQueryDeviceStringEXT"));
    });
    if (!failure.empty()) throw Error(Error::Kind::Unsupported, "GPU: " + failure);
    return gEgl;
}

const GlApi& gl() {
    static std::once_flag once;
    static std::string missing;
    std::call_once(once, [] {
        const EglApi& e = egl();
#define ENVMAP_GL_LOAD(name)                                                                     \
    gGl.name = reinterpret_cast<decltype(gGl.name)>(e.GetProcAddress("gl" #name));               \
    if (!gGl.name && missing.empty()) missing = "gl" #name;
        ENVMAP_GL_FUNCTIONS(ENVMAP_GL_LOAD)
#undef ENVMAP_GL_LOAD
    });
    if (!missing.empty())
        throw Error(Error::Kind::Unsupported, "GPU: the OpenGL driver does not provide " + missing +
                                                  " (OpenGL 4.5 core is required)");
    return gGl;
}

const char* eglErrorName(EGLint code) {
    switch (code) {
        case EGL_SUCCESS: return "EGL_SUCCESS";
        case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
        case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
        case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
        case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
        case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
        case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
        case EGL_BAD_CURRENT_SURFACE: return "EGL_BAD_CURRENT_SURFACE";
        case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
        case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
        case EGL_BAD_NATIVE_PIXMAP: return "EGL_BAD_NATIVE_PIXMAP";
        case EGL_BAD_NATIVE_WINDOW: return "EGL_BAD_NATIVE_WINDOW";
        case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
        case EGL_BAD_SURFACE: return "EGL_BAD_SURFACE";
        case EGL_CONTEXT_LOST: return "EGL_CONTEXT_LOST";
        default: return "unknown EGL error";
    }
}

bool hasExtension(const char* list, const char* name) {
    if (!list || !name || !*name) return false;
    const std::size_t n = std::strlen(name);
    for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
        const bool startOk = p == list || p[-1] == ' ';
        const bool endOk = p[n] == '\0' || p[n] == ' ';
        if (startOk && endOk) return true;
    }
    return false;
}

}  // namespace envmap::gpu
