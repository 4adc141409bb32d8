// RAII handles for GL objects. Each owns one GL name and deletes it when it goes out of
// scope; handles are move-only. They must be destroyed while their context is current
// (inside a gpu::Context::Current scope), which every user in this library ensures by
// declaring them inside that scope or as members of the context itself.
#pragma once

#include "gl/gl_api.h"

#include <utility>

namespace envmap::gpu {

template <class Traits> class Handle {
public:
    Handle() = default;
    explicit Handle(GLuint id) : id_(id) {}
    ~Handle() { reset(); }
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
    Handle& operator=(Handle&& o) noexcept {
        if (this != &o) {
            reset();
            id_ = std::exchange(o.id_, 0);
        }
        return *this;
    }
    GLuint id() const { return id_; }
    explicit operator bool() const { return id_ != 0; }
    void reset() {
        if (id_) Traits::destroy(id_);
        id_ = 0;
    }

private:
    GLuint id_ = 0;
};

struct TextureTraits { static void destroy(GLuint id) { gl().DeleteTextures(1, &id); } };
struct FramebufferTraits { static void destroy(GLuint id) { gl().DeleteFramebuffers(1, &id); } };
struct RenderbufferTraits { static void destroy(GLuint id) { gl().DeleteRenderbuffers(1, &id); } };
struct BufferTraits { static void destroy(GLuint id) { gl().DeleteBuffers(1, &id); } };
struct VertexArrayTraits { static void destroy(GLuint id) { gl().DeleteVertexArrays(1, &id); } };
struct SamplerTraits { static void destroy(GLuint id) { gl().DeleteSamplers(1, &id); } };
struct QueryTraits { static void destroy(GLuint id) { gl().DeleteQueries(1, &id); } };
struct ShaderTraits { static void destroy(GLuint id) { gl().DeleteShader(id); } };
struct ProgramTraits { static void destroy(GLuint id) { gl().DeleteProgram(id); } };

using Texture = Handle<TextureTraits>;
using Framebuffer = Handle<FramebufferTraits>;
using Renderbuffer = Handle<RenderbufferTraits>;
using Buffer = Handle<BufferTraits>;
using VertexArray = Handle<VertexArrayTraits>;
using Sampler = Handle<SamplerTraits>;
using Query = Handle<QueryTraits>;
using Shader = Handle<ShaderTraits>;
using Program = Handle<ProgramTraits>;

// Creators (DSA, GL 4.5). They check for GL errors and throw envmap::Error.
Texture makeTexture(GLenum target);
Framebuffer makeFramebuffer();
Renderbuffer makeRenderbuffer();
Buffer makeBuffer();
VertexArray makeVertexArray();
Sampler makeSampler();

// Throws Error if glGetError reports anything; `what` names the operation.
// GL_OUT_OF_MEMORY is Error(Unsupported) (the request is too large for this GPU),
// anything else Error(Internal) (a bug in the caller).
void checkGl(const char* what);

// Throws Error(Internal) unless the framebuffer is complete.
void checkFramebuffer(GLuint fbo, const char* what);

// The per-face passes of a program that writes one layer of a 2D array texture per draw:
// binds `fbo`, and for each layer of `layers` attaches level 0's layer of `target`, sets the
// int uniform `faceUniform` of `program` to the layer and draws the full-screen triangle of
// the bound vertex array over a w x h viewport (depth, blending and scissor off). Checks the
// framebuffer (on the first layer) and GL errors, naming `what`; returns the passes drawn.
int drawLayerPasses(GLuint fbo, GLuint target, int layers, int w, int h, GLuint program, GLint faceUniform, const char* what);

}  // namespace envmap::gpu
