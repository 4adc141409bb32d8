// GPU conversion (docs/gpu.md). The CPU prepares a border-padded copy of the source with
// EnvSampler::fetch — the very texels the CPU filter would read beyond each face edge and
// outside each disk — so that the shader's lookups (shaders/sampler.glsl: texelFetch and
// float weights, the same blends) reproduce EnvSampler::sample up to float rounding.
#include "envmap/error.h"
#include "envmap/gpu.h"
#include "envmap/parallel.h"
#include "envmap/sampler.h"
#include "gl/context.h"

#include <chrono>
#include <cmath>
#include <optional>

namespace envmap {

static_assert(int(Format::Cube) == 0 && int(Format::LatLong) == 1 && int(Format::Sphere) == 2 &&
                  int(Format::Paraboloid) == 3,
              "shaders/mapping/common.glsl FORMAT_* values");
static_assert(int(Grid::Cell) == 0 && int(Grid::Node) == 1, "shaders/mapping/common.glsl GRID_* values");

namespace {

using Clock = std::chrono::steady_clock;
bool disk(Format f) { return f == Format::Sphere || f == Format::Paraboloid; }
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

GLenum internalFormat(int channels) {
    static const GLenum f[] = {GL_R32F, GL_RG32F, GL_RGB32F, GL_RGBA32F};
    return f[channels - 1];
}
GLenum pixelFormat(int channels) {
    static const GLenum f[] = {GL_RED, GL_RG, GL_RGB, GL_RGBA};
    return f[channels - 1];
}

}  // namespace

EnvMap convertGpu(GpuContext& context, const EnvMap& src, const ConvertOptions& o, GpuTimings* timings) {
    const auto t0 = Clock::now();
    GpuTimings t;
    if (src.empty()) throw Error(Error::Kind::Usage, "convert (gpu): the source map is empty");
    const int size = o.size > 0 ? o.size : defaultSize(src.format(), src.size(), o.to);
    EnvMap dst(o.to, size, src.channels(), o.grid);
    auto progress = [&](double f) {
        if (o.progress && !o.progress(f)) throw Error(Error::Kind::Output, "convert: cancelled");
    };
    progress(0.0);

    // --- CPU preparation: NaN policy, then the padded source (faces of (w+2) x (h+2)).
    auto tp = Clock::now();
    std::int64_t bad = 0;
    for (float v : src.storage().pixels()) bad += !std::isfinite(v);
    t.nonFiniteSource = bad;
    if (bad > 0 && o.nan == NanPolicy::Error)
        throw Error(Error::Kind::Numeric, "convert: the source has " + std::to_string(bad) +
                                              " NaN/Inf values (use --nan repair or keep)");
    std::optional<EnvMap> repaired;
    if (bad > 0 && o.nan == NanPolicy::Repair) {
        repaired = src;
        for (float& v : repaired->storage().pixels())
            if (!std::isfinite(v)) v = 0.0f;
    }
    const EnvMap& source = repaired ? *repaired : src;
    // The area filter integrates the bilinear reconstruction (as convert.cpp does).
    const bool area = o.filter == Filter::Area;
    const Filter lookup = area ? Filter::Bilinear : o.filter;
    const EnvSampler sampler(source, lookup);
    const int sw = source.faceWidth(), sh = source.faceHeight(), c = source.channels(), sf = source.faceCount();
    constexpr int kPad = 2;  // SOURCE_PAD in shaders/sampler.glsl: the bicubic footprint's reach
    const int pw = sw + 2 * kPad, ph = sh + 2 * kPad;
    std::vector<float> padded(std::size_t(pw) * ph * sf * c);
    parallelFor(std::int64_t(ph) * sf, o.threads, [&](std::int64_t b, std::int64_t e, int) {
        for (std::int64_t r = b; r < e; ++r) {
            const int face = int(r / ph), py = int(r % ph);
            float* out = padded.data() + std::size_t(r) * pw * c;
            const int y = py - kPad;
            const bool plain = !disk(source.format()) && y >= 0 && y < sh;  // interior row: the map itself
            for (int px = 0; px < pw; ++px, out += c) {
                const int x = px - kPad;
                if (plain && x == 0) {
                    std::copy_n(source.face(face).row(y), std::size_t(sw) * c, out);
                    px += sw - 1;
                    out += std::size_t(sw - 1) * c;
                    continue;
                }
                std::copy_n(sampler.fetch(face, x, y), c, out);
            }
        }
    });
    // The sphere map's rim value (EnvSampler blends to it in the outermost ring): the
    // sampler's own value at the rim point, where the blend weight is 1.
    float rimMean[4] = {0, 0, 0, 0};
    if (source.format() == Format::Sphere && lookup != Filter::Nearest) sampler.sampleFace(0, 1.0, 0.5, rimMean);
    t.prepare = since(tp);

    const int fw = dst.faceWidth(), fh = dst.faceHeight(), df = dst.faceCount();
    const bool diskOut = disk(o.to);
    const bool rotate = o.rotation != Mat3d(1.0);

    GpuContext::Impl& ctx = context.impl();
    GpuContext::Impl::Current current(ctx);
    const GpuInfo& info = ctx.info();
    const int maxSize = std::max(pw, std::max(ph, std::max(fw, fh)));
    if (maxSize > info.maxTextureSize || std::max(sf, df) > info.maxArrayLayers)
        throw Error(Error::Kind::Unsupported, "convert (gpu): a " + std::to_string(maxSize) +
                                                  "-texel face exceeds this GPU's texture limit of " +
                                                  std::to_string(info.maxTextureSize) + " (use --device cpu)");
    const gpu::GlApi& g = gpu::gl();
    gpu::checkGl("the start of a GPU conversion");  // errors left by earlier users are theirs, not ours

    gpu::ProgramDesc desc;
    desc.stages = {{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "convert.frag"}};
    desc.defines = {{"FORMAT_IN", std::to_string(int(source.format()))},
                    {"FORMAT_OUT", std::to_string(int(o.to))},
                    {"GRID_IN", std::to_string(int(source.grid()))},
                    {"GRID_OUT", std::to_string(int(o.grid))},
                    {"FILTER", area ? "3" : o.filter == Filter::Nearest ? "0" : o.filter == Filter::Bilinear ? "1" : "2"},
                    {"OUTSIDE_ZERO", diskOut && o.outside == Outside::Zero ? "1" : "0"}};
    if (area)  // kOversample and kMaxArea of convert.cpp
        desc.defines.insert(desc.defines.end(), {{"AREA_OVERSAMPLE", "2.0"}, {"AREA_MAX", "32"}});
    const GLuint prog = ctx.program(desc, &t.compile);

    // --- Upload.
    auto tu = Clock::now();
    gpu::Texture srcTex = gpu::makeTexture(GL_TEXTURE_2D_ARRAY);
    g.TextureStorage3D(srcTex.id(), 1, internalFormat(c), pw, ph, sf);
    g.TextureSubImage3D(srcTex.id(), 0, 0, 0, 0, pw, ph, sf, pixelFormat(c), GL_FLOAT, padded.data());
    g.TextureParameteri(srcTex.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    g.TextureParameteri(srcTex.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gpu::checkGl("the source upload");
    g.Finish();
    t.upload = since(tu);
    progress(0.1);

    // --- Draw: one pass per output face into one layer of an RGBA32F array texture.
    auto td = Clock::now();
    gpu::Texture dstTex = gpu::makeTexture(GL_TEXTURE_2D_ARRAY);
    g.TextureStorage3D(dstTex.id(), 1, GL_RGBA32F, fw, fh, df);
    gpu::Framebuffer fbo = gpu::makeFramebuffer();
    gpu::checkGl("the output texture allocation");
    g.UseProgram(prog);
    g.BindVertexArray(ctx.emptyVertexArray());
    g.BindTextureUnit(0, srcTex.id());
    g.ProgramUniform2i(prog, g.GetUniformLocation(prog, "uSourceSize"), sw, sh);
    g.ProgramUniform2i(prog, g.GetUniformLocation(prog, "uOutSize"), fw, fh);
    g.ProgramUniform1i(prog, g.GetUniformLocation(prog, "uRotate"), rotate ? 1 : 0);
    g.ProgramUniform4f(prog, g.GetUniformLocation(prog, "uRimMean"), rimMean[0], rimMean[1], rimMean[2], rimMean[3]);
    const Mat3d inv = glm::transpose(o.rotation);
    float m[9];
    for (int col = 0; col < 3; ++col)
        for (int row = 0; row < 3; ++row) m[col * 3 + row] = float(inv[col][row]);
    g.ProgramUniformMatrix3fv(prog, g.GetUniformLocation(prog, "uInverse"), 1, GL_FALSE, m);
    const GLint faceLoc = g.GetUniformLocation(prog, "uFace");
    g.Disable(GL_DEPTH_TEST);
    g.Disable(GL_BLEND);
    g.Disable(GL_SCISSOR_TEST);
    g.Viewport(0, 0, fw, fh);
    g.BindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo.id());
    for (int face = 0; face < df; ++face) {
        g.NamedFramebufferTextureLayer(fbo.id(), GL_COLOR_ATTACHMENT0, dstTex.id(), 0, face);
        if (face == 0) gpu::checkFramebuffer(fbo.id(), "the conversion output");
        g.ProgramUniform1i(prog, faceLoc, face);
        g.DrawArrays(GL_TRIANGLES, 0, 3);
        ++t.passes;
    }
    g.BindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    gpu::checkGl("the conversion passes");
    g.Finish();
    t.draw = since(td);
    progress(0.9);

    // --- Read-back: the whole array at once; layers are faces, rows bottom-up = stored order.
    auto tr = Clock::now();
    Image& out = dst.storage();
    g.GetTextureImage(dstTex.id(), 0, pixelFormat(c), GL_FLOAT, GLsizei(out.pixels().size() * sizeof(float)),
                      out.data());
    gpu::checkGl("the read-back");
    t.readback = since(tr);
    g.UseProgram(0);
    g.BindVertexArray(0);
    g.BindTextureUnit(0, 0);
    progress(1.0);

    t.total = since(t0);
    if (timings) *timings = t;
    return dst;
}

EnvMap convertGpu(const EnvMap& src, const ConvertOptions& options, GpuTimings* timings) {
    const auto t0 = Clock::now();
    GpuContext& ctx = GpuContext::shared();
    GpuTimings t;
    EnvMap r = convertGpu(ctx, src, options, &t);
    t.total = since(t0);
    if (timings) *timings = t;
    return r;
}

}  // namespace envmap
