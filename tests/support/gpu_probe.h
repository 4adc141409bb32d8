// The GLSL mapping probe shared by the GPU and stability tests: shaders/test/mapping_probe.frag
// evaluated over a texture of RGBA inputs, one fragment per input. Needs the GL back-end
// (include only under ENVMAP_HAS_GL) and a current-able shared context.
#pragma once

#include "envmap/envmap.h"
#include "gl/context.h"

#include <string>
#include <vector>

namespace envmap::test {

// MODE 0: toFace of the input direction (face, u, v); other modes: see mapping_probe.frag.
// `input` holds w * h RGBA texels; returns w * h RGBA results.
inline std::vector<float> runMappingProbe(Format f, int mode, const std::vector<float>& input, int w, int h) {
    gpu::Context& ctx = gpu::contextOf(GpuContext::shared());
    gpu::Context::Current current(ctx);
    const gpu::GlApi& g = gpu::gl();
    gpu::ProgramDesc desc;
    desc.stages = {{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "test/mapping_probe.frag"}};
    desc.defines = {{"FORMAT", std::to_string(int(f))}, {"MODE", std::to_string(mode)}};
    const GLuint prog = ctx.program(desc);
    gpu::Texture in = gpu::makeTexture(GL_TEXTURE_2D), out = gpu::makeTexture(GL_TEXTURE_2D);
    g.TextureStorage2D(in.id(), 1, GL_RGBA32F, w, h);
    g.TextureSubImage2D(in.id(), 0, 0, 0, w, h, GL_RGBA, GL_FLOAT, input.data());
    g.TextureStorage2D(out.id(), 1, GL_RGBA32F, w, h);
    gpu::Framebuffer fbo = gpu::makeFramebuffer();
    g.NamedFramebufferTexture(fbo.id(), GL_COLOR_ATTACHMENT0, out.id(), 0);
    gpu::checkFramebuffer(fbo.id(), "the mapping probe");
    g.BindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo.id());
    g.Viewport(0, 0, w, h);
    g.UseProgram(prog);
    g.BindVertexArray(ctx.emptyVertexArray());
    g.BindTextureUnit(0, in.id());
    g.DrawArrays(GL_TRIANGLES, 0, 3);
    std::vector<float> r(std::size_t(w) * h * 4);
    g.GetTextureImage(out.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(r.size() * sizeof(float)), r.data());
    g.BindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    g.UseProgram(0);
    gpu::checkGl("the mapping probe");
    return r;
}

}  // namespace envmap::test
