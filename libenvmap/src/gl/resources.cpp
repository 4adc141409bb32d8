#include "gl/resources.h"

#include "envmap/error.h"

#include <cstdio>
#include <string>

namespace envmap::gpu {

namespace {

const char* glErrorName(GLenum e) {
    switch (e) {
        case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
        case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
        case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
        case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
        case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
        case GL_STACK_OVERFLOW: return "GL_STACK_OVERFLOW";
        case GL_STACK_UNDERFLOW: return "GL_STACK_UNDERFLOW";
        default: return "unknown GL error";
    }
}

}  // namespace

void checkGl(const char* what) {
    const GlApi& g = gl();
    GLenum first = g.GetError();
    if (first == GL_NO_ERROR) return;
    std::string names = glErrorName(first);
    bool oom = first == GL_OUT_OF_MEMORY;
    for (int i = 0; i < 8; ++i) {  // drain the (possibly several) error flags
        const GLenum e = g.GetError();
        if (e == GL_NO_ERROR) break;
        names += std::string(", ") + glErrorName(e);
        oom = oom || e == GL_OUT_OF_MEMORY;
    }
    if (oom)
        throw Error(Error::Kind::Unsupported, std::string("GPU: out of GPU memory during ") + what + " (" + names +
                                                  "); use a smaller size or the CPU back-end (convert and preview: --device cpu; bake: --method embree)");
    throw Error(Error::Kind::Internal, std::string("GPU: OpenGL error during ") + what + ": " + names);
}

void checkFramebuffer(GLuint fbo, const char* what) {
    const GLenum s = gl().CheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER);
    if (s != GL_FRAMEBUFFER_COMPLETE)
        throw Error(Error::Kind::Internal, std::string("GPU: framebuffer for ") + what +
                                               " is incomplete (status 0x" + [&] {
                                                   char b[16];
                                                   std::snprintf(b, sizeof b, "%04x", unsigned(s));
                                                   return std::string(b);
                                               }() + ")");
}

int drawLayerPasses(GLuint fbo, GLuint target, int layers, int w, int h, GLuint program, GLint faceUniform, const char* what) {
    const GlApi& g = gl();
    g.Disable(GL_DEPTH_TEST);
    g.Disable(GL_BLEND);
    g.Disable(GL_SCISSOR_TEST);
    g.Viewport(0, 0, w, h);
    g.BindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
    for (int layer = 0; layer < layers; ++layer) {
        g.NamedFramebufferTextureLayer(fbo, GL_COLOR_ATTACHMENT0, target, 0, layer);
        if (layer == 0) checkFramebuffer(fbo, what);
        g.ProgramUniform1i(program, faceUniform, layer);
        g.DrawArrays(GL_TRIANGLES, 0, 3);
    }
    g.BindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    checkGl(what);
    return layers;
}

Texture makeTexture(GLenum target) {
    GLuint id = 0;
    gl().CreateTextures(target, 1, &id);
    Texture t(id);
    checkGl("glCreateTextures");
    return t;
}
Framebuffer makeFramebuffer() {
    GLuint id = 0;
    gl().CreateFramebuffers(1, &id);
    Framebuffer f(id);
    checkGl("glCreateFramebuffers");
    return f;
}
Renderbuffer makeRenderbuffer() {
    GLuint id = 0;
    gl().CreateRenderbuffers(1, &id);
    Renderbuffer r(id);
    checkGl("glCreateRenderbuffers");
    return r;
}
Buffer makeBuffer() {
    GLuint id = 0;
    gl().CreateBuffers(1, &id);
    Buffer b(id);
    checkGl("glCreateBuffers");
    return b;
}
VertexArray makeVertexArray() {
    GLuint id = 0;
    gl().CreateVertexArrays(1, &id);
    VertexArray v(id);
    checkGl("glCreateVertexArrays");
    return v;
}
Sampler makeSampler() {
    GLuint id = 0;
    gl().CreateSamplers(1, &id);
    Sampler s(id);
    checkGl("glCreateSamplers");
    return s;
}

}  // namespace envmap::gpu
