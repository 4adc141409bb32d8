// GPU conversion (docs/gpu.md). The CPU prepares a border-padded copy of the source
// (gl/padded.h: EnvSampler::fetch, the very texels the CPU filter would read beyond each
// face edge and outside each disk) so that the shader's lookups (shaders/sampler.glsl: texelFetch and
// float weights, the same blends) reproduce EnvSampler::sample up to float rounding.
#include "envmap/convention.h"
#include "envmap/error.h"
#include "envmap/gpu.h"
#include "envmap/parallel.h"
#include "envmap/sampler.h"
#include "gl/context.h"
#include "gl/padded.h"
#include "kernels.h"
#include "shared_constants.h"

#include <chrono>
#include <cmath>
#include <optional>

namespace envmap {

static_assert(int(Format::Cube) == shared::FORMAT_CUBE && int(Format::LatLong) == shared::FORMAT_LATLONG &&
                  int(Format::Sphere) == shared::FORMAT_SPHERE && int(Format::Paraboloid) == shared::FORMAT_PARABOLOID &&
                  int(Format::OctahedralEqualArea) == shared::FORMAT_OCTAHEDRAL_EQUAL_AREA &&
                  int(Format::Octahedral) == shared::FORMAT_OCTAHEDRAL && int(Format::Eac) == shared::FORMAT_EAC,
              "shared_constants.h FORMAT_* values");
static_assert(int(Grid::Cell) == shared::GRID_CELL && int(Grid::Node) == shared::GRID_NODE,
              "shared_constants.h GRID_* values");

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The CPU's share: the NaN policy, then the padded source (faces of (w + 2 SOURCE_PAD)^2).
struct PreparedSource {
    std::optional<EnvMap> repaired;  // NanPolicy::Repair's copy, when the source has NaN/Inf
    const EnvMap* map = nullptr;     // the source the GPU reads: src or *repaired
    Filter lookup = Filter::Nearest; // the point filter (the area filter integrates bilinear lookups)
    gpu::PadOptions pad;
    std::vector<float> texels;
    float rimMean[4] = {0, 0, 0, 0};  // sphere: EnvSampler's value at the rim
};

void prepareSource(const EnvMap& src, const ConvertOptions& o, PreparedSource& p, GpuTimings& t) {
    std::int64_t bad = 0;
    for (float v : src.storage().pixels()) bad += !std::isfinite(v);
    t.nonFiniteSource = bad;
    if (bad > 0 && o.nan == NanPolicy::Error)
        throw Error(Error::Kind::Numeric, "convert: the source has " + std::to_string(bad) +
                                              " NaN/Inf values (use --nan repair or keep)");
    if (bad > 0 && o.nan == NanPolicy::Repair) {
        p.repaired = src;
        for (float& v : p.repaired->storage().pixels())
            if (!std::isfinite(v)) v = 0.0f;
    }
    p.map = p.repaired ? &*p.repaired : &src;
    // The area filter integrates the bilinear reconstruction (as convert.cpp does).
    p.lookup = o.filter == Filter::Area ? Filter::Bilinear : o.filter;
    const EnvSampler sampler(*p.map, p.lookup);
    p.pad.pad = shared::SOURCE_PAD;  // the bicubic footprint's reach
    p.pad.threads = o.threads;
    p.texels = gpu::paddedTexels(sampler, p.pad);
    // The sphere map's rim value (EnvSampler blends to it in the outermost ring): the
    // sampler's own value at the rim point, where the blend weight is 1.
    if (seamsOf(p.map->format()) == Seams::DiskRimPoint && p.lookup != Filter::Nearest) sampler.sampleFace(0, 1.0, 0.5, p.rimMean);
}

GLuint conversionProgram(gpu::Context& ctx, const EnvMap& source, const ConvertOptions& o, double* compile) {
    gpu::ProgramDesc desc;
    desc.stages = {{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "convert.frag"}};
    const char* filter = o.filter == Filter::Area       ? "3"
                         : o.filter == Filter::Nearest  ? "0"
                         : o.filter == Filter::Bilinear ? "1"
                                                        : "2";
    desc.defines = {{"FORMAT_IN", std::to_string(int(source.format()))},
                    {"FORMAT_OUT", std::to_string(int(o.to))},
                    {"GRID_IN", std::to_string(int(source.grid()))},
                    {"GRID_OUT", std::to_string(int(o.grid))},
                    {"FILTER", filter},
                    {"OUTSIDE_ZERO", isDisk(o.to) && o.outside == Outside::Zero ? "1" : "0"}};
    return ctx.program(desc, compile);
}

// One full-screen pass per output face into one layer of an RGBA32F array texture.
gpu::Texture drawFaces(gpu::Context& ctx, GLuint prog, GLuint source, const PreparedSource& p, const EnvMap& dst,
                       const ConvertOptions& o, GpuTimings& t) {
    const gpu::GlApi& g = gpu::gl();
    const int fw = dst.faceWidth(), fh = dst.faceHeight(), df = dst.faceCount();
    gpu::Texture dstTex = gpu::makeTexture(GL_TEXTURE_2D_ARRAY);
    g.TextureStorage3D(dstTex.id(), 1, GL_RGBA32F, fw, fh, df);
    gpu::Framebuffer fbo = gpu::makeFramebuffer();
    gpu::checkGl("the output texture allocation");
    g.UseProgram(prog);
    g.BindVertexArray(ctx.emptyVertexArray());
    g.BindTextureUnit(0, source);
    g.ProgramUniform2i(prog, g.GetUniformLocation(prog, "uSourceSize"), p.map->faceWidth(), p.map->faceHeight());
    g.ProgramUniform2i(prog, g.GetUniformLocation(prog, "uOutSize"), fw, fh);
    g.ProgramUniform1i(prog, g.GetUniformLocation(prog, "uRotate"), o.rotation != Mat3d(1.0) ? 1 : 0);
    const float* rim = p.rimMean;
    g.ProgramUniform4f(prog, g.GetUniformLocation(prog, "uRimMean"), rim[0], rim[1], rim[2], rim[3]);
    const Mat3d inv = glm::transpose(o.rotation);
    float m[9];
    for (int col = 0; col < 3; ++col)
        for (int row = 0; row < 3; ++row) m[col * 3 + row] = float(inv[col][row]);
    g.ProgramUniformMatrix3fv(prog, g.GetUniformLocation(prog, "uInverse"), 1, GL_FALSE, m);
    t.passes += gpu::drawLayerPasses(fbo.id(), dstTex.id(), df, fw, fh, prog, g.GetUniformLocation(prog, "uFace"),
                                     "the conversion passes");
    g.Finish();
    return dstTex;
}

}  // namespace

EnvMap convertGpu(GpuContext& context, const EnvMap& src, const ConvertOptions& options, GpuTimings* timings) {
    const auto t0 = Clock::now();
    GpuTimings t;
    if (src.empty()) throw Error(Error::Kind::Usage, "convert (gpu): the source map is empty");
    // The conventions of the source and the output fold into the rotation, as on the CPU.
    ConvertOptions o = options;
    o.rotation = conventionRotation(src.convention(), src.format(), o.convention, o.to, o.rotation);
    const int size = o.size > 0 ? o.size : defaultSize(src.format(), src.size(), o.to);
    EnvMap dst(o.to, size, src.channels(), o.grid);
    dst.setConvention(o.convention);
    auto progress = [&](double f) {
        if (o.progress && !o.progress(f)) throw Error(Error::Kind::Output, "convert: cancelled");
    };
    progress(0.0);

    auto tp = Clock::now();
    PreparedSource p;
    prepareSource(src, o, p, t);
    const EnvMap& source = *p.map;
    t.prepare = since(tp);

    gpu::Context& ctx = gpu::contextOf(context);
    gpu::Context::Current current(ctx);
    const GpuInfo& info = ctx.info();
    const int pw = source.faceWidth() + 2 * p.pad.pad, ph = source.faceHeight() + 2 * p.pad.pad;
    const int maxSize = std::max(pw, std::max(ph, std::max(dst.faceWidth(), dst.faceHeight())));
    if (maxSize > info.maxTextureSize || std::max(source.faceCount(), dst.faceCount()) > info.maxArrayLayers)
        throw Error(Error::Kind::Unsupported, "convert (gpu): a " + std::to_string(maxSize) +
                                                  "-texel face exceeds this GPU's texture limit of " +
                                                  std::to_string(info.maxTextureSize) + " (use --device cpu)");
    const gpu::GlApi& g = gpu::gl();
    gpu::checkGl("the start of a GPU conversion");  // errors left by earlier users are theirs, not ours
    const GLuint prog = conversionProgram(ctx, source, o, &t.compile);

    auto tu = Clock::now();
    gpu::Texture srcTex = gpu::makeTexture(GL_TEXTURE_2D_ARRAY);
    g.TextureStorage3D(srcTex.id(), 1, gpu::floatInternalFormat(source.channels()), pw, ph, source.faceCount());
    gpu::uploadPadded(srcTex.id(), 0, 0, source, p.pad, p.texels);
    g.TextureParameteri(srcTex.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    g.TextureParameteri(srcTex.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gpu::checkGl("the source upload");
    g.Finish();
    t.upload = since(tu);
    progress(0.1);

    auto td = Clock::now();
    const gpu::Texture dstTex = drawFaces(ctx, prog, srcTex.id(), p, dst, o, t);
    t.draw = since(td);
    progress(0.9);

    // Read-back: the whole array at once; layers are faces, rows bottom-up = stored order.
    auto tr = Clock::now();
    Image& out = dst.storage();
    g.GetTextureImage(dstTex.id(), 0, gpu::floatPixelFormat(source.channels()), GL_FLOAT,
                      GLsizei(out.pixels().size() * sizeof(float)), out.data());
    gpu::checkGl("the read-back");
    t.readback = since(tr);
    g.UseProgram(0);
    g.BindVertexArray(0);
    g.BindTextureUnit(0, 0);
    progress(1.0);

    t.total = since(t0);
    if (timings) *timings = t;
    if (o.outside == Outside::Alpha) return detail::withCoverageAlpha(dst);
    return dst;
}

EnvMap convertGpu(const EnvMap& src, const ConvertOptions& options, GpuTimings* timings) {
    return gpu::onSharedContext(timings, [&](GpuContext& ctx, GpuTimings* t) { return convertGpu(ctx, src, options, t); });
}

}  // namespace envmap
