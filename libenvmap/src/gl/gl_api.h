// Run-time loading of EGL and the OpenGL 4.5 core entry points this library uses.
//
// libEGL.so.1 is opened with dlopen on the first GPU request (never at start-up: a CPU-only
// run does not load EGL or GL), and GL functions are fetched with eglGetProcAddress, which
// returns context-independent pointers for core functions (EGL 1.5, section 3.10 /
// EGL_KHR_get_all_proc_addresses). The prototypes of <GL/glcorearb.h> and <EGL/egl.h> are
// used only for their types (decltype); no symbol of libGL/libEGL is linked.
//
// To use another GL function (bakers, preview), add it to ENVMAP_GL_FUNCTIONS below.
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/glcorearb.h>
#include <EGL/egl.h>
#include <EGL/eglext.h>

namespace envmap::gpu {

#define ENVMAP_GL_FUNCTIONS(X)                                                                                  \
    X(GetError) X(GetString) X(GetStringi) X(GetIntegerv) X(GetFloatv) X(Enable) X(Disable) X(Finish) X(Flush) \
    X(Viewport) X(Scissor) X(ClearColor) X(ClearDepth) X(Clear) X(DepthFunc) X(DepthMask) X(ColorMask)         \
    X(BlendFunc) X(CullFace) X(FrontFace) X(PixelStorei) X(ReadPixels) X(DrawArrays) X(DrawElements)           \
    X(DrawArraysInstanced) X(DrawElementsInstanced)                                                             \
    X(CreateTextures) X(DeleteTextures) X(TextureStorage2D) X(TextureStorage3D)                                 \
    X(TextureStorage2DMultisample) X(TextureSubImage2D) X(TextureSubImage3D) X(TextureParameteri)               \
    X(TextureParameterf) X(GenerateTextureMipmap) X(BindTextureUnit) X(GetTextureImage) X(GetTextureSubImage)   \
    X(ClearTexImage) X(CreateSamplers) X(DeleteSamplers) X(SamplerParameteri) X(SamplerParameterf)              \
    X(BindSampler) X(BindImageTexture)                                                                          \
    X(CreateFramebuffers) X(DeleteFramebuffers) X(NamedFramebufferTexture) X(NamedFramebufferTextureLayer)      \
    X(NamedFramebufferRenderbuffer) X(NamedFramebufferDrawBuffer) X(NamedFramebufferDrawBuffers)                \
    X(NamedFramebufferReadBuffer) X(CheckNamedFramebufferStatus) X(BindFramebuffer) X(BlitNamedFramebuffer)     \
    X(ClearNamedFramebufferfv)                                                                                  \
    X(CreateRenderbuffers) X(DeleteRenderbuffers) X(NamedRenderbufferStorage)                                   \
    X(NamedRenderbufferStorageMultisample)                                                                      \
    X(CreateBuffers) X(DeleteBuffers) X(NamedBufferStorage) X(NamedBufferData) X(NamedBufferSubData)            \
    X(GetNamedBufferSubData) X(BindBufferBase) X(BindBuffer)                                                    \
    X(CreateVertexArrays) X(DeleteVertexArrays) X(BindVertexArray) X(VertexArrayVertexBuffer)                   \
    X(VertexArrayElementBuffer) X(EnableVertexArrayAttrib) X(VertexArrayAttribFormat)                           \
    X(VertexArrayAttribBinding)                                                                                 \
    X(CreateShader) X(DeleteShader) X(ShaderSource) X(CompileShader) X(GetShaderiv) X(GetShaderInfoLog)         \
    X(CreateProgram) X(DeleteProgram) X(AttachShader) X(DetachShader) X(LinkProgram) X(GetProgramiv)            \
    X(GetProgramInfoLog) X(UseProgram) X(GetUniformLocation) X(ProgramUniform1i) X(ProgramUniform1f)            \
    X(ProgramUniform2i) X(ProgramUniform2f) X(ProgramUniform3f) X(ProgramUniform4f)                             \
    X(ProgramUniformMatrix3fv) X(ProgramUniformMatrix4fv) X(DispatchCompute) X(MemoryBarrier)                   \
    X(CreateQueries) X(DeleteQueries) X(QueryCounter) X(GetQueryObjectui64v)

// The GL entry points, named without the "gl" prefix: gl().TextureStorage2D(...).
struct GlApi {
#define ENVMAP_GL_MEMBER(name) decltype(&::gl##name) name = nullptr;
    ENVMAP_GL_FUNCTIONS(ENVMAP_GL_MEMBER)
#undef ENVMAP_GL_MEMBER
};

// The EGL entry points (core ones from dlsym, extensions through eglGetProcAddress;
// extension pointers are null when the implementation lacks them).
struct EglApi {
    decltype(&::eglGetProcAddress) GetProcAddress = nullptr;
    decltype(&::eglGetError) GetError = nullptr;
    decltype(&::eglQueryString) QueryString = nullptr;
    decltype(&::eglInitialize) Initialize = nullptr;
    decltype(&::eglTerminate) Terminate = nullptr;
    decltype(&::eglBindAPI) BindAPI = nullptr;
    decltype(&::eglChooseConfig) ChooseConfig = nullptr;
    decltype(&::eglCreateContext) CreateContext = nullptr;
    decltype(&::eglDestroyContext) DestroyContext = nullptr;
    decltype(&::eglMakeCurrent) MakeCurrent = nullptr;
    decltype(&::eglGetCurrentContext) GetCurrentContext = nullptr;
    decltype(&::eglGetCurrentDisplay) GetCurrentDisplay = nullptr;
    decltype(&::eglGetCurrentSurface) GetCurrentSurface = nullptr;
    PFNEGLGETPLATFORMDISPLAYEXTPROC GetPlatformDisplayEXT = nullptr;
    PFNEGLQUERYDEVICESEXTPROC QueryDevicesEXT = nullptr;
    PFNEGLQUERYDEVICESTRINGEXTPROC QueryDeviceStringEXT = nullptr;
};

// Opens libEGL.so.1 once per process. Throws Error(Unsupported) naming what is missing.
const EglApi& egl();

// Fills the GL table once (needs egl()). Throws Error(Unsupported) naming the first
// function the driver does not provide.
const GlApi& gl();

// "EGL_BAD_ALLOC" etc. for an eglGetError() code.
const char* eglErrorName(EGLint code);

// True if the space-separated extension list contains `name` as a whole word.
bool hasExtension(const char* list, const char* name);

}  // namespace envmap::gpu
