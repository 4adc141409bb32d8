// The fast specular chain on the GPU (gpu.h: prefilterSpecularGpu; docs/ibl.md, GPU
// prefiltering). The CPU makes what both devices share: the level and roughness rules
// (specularRoughness), the source cube (ibl::rgbCube, the area filter), its solid-angle mip
// pyramid (cubeMipPyramid), the levels of roughness 0 (the source resampled, as on the CPU)
// and each level's sample pattern (ibl::lobeSamples: the Hammersley points, their weights and
// their levels before the direction's term; ibl::lobeSampleCount: the same counts). The GPU
// runs importanceLevel's per-texel loop (shaders/ibl/prefilter.frag): one full-screen pass per
// face into an RGBA32F array texture, read back into a cell-grid cube as convertGpu reads
// its faces.
#include "ibl/ibl_gpu_internal.h"
#include "ibl/ibl_internal.h"

#include "envmap/error.h"
#include "envmap/io.h"
#include "envmap/sampler.h"
#include "gl/context.h"
#include "gl/padded.h"

#include <chrono>
#include <cmath>
#include <string>

namespace envmap {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The pyramid levels 0 .. maxLevel as one RGBA32F 2D array texture, a layer per face, level l
// at x = sum_{k < l} (size >> k) + 2 l, each face grown by one texel of EnvSampler::fetch (the
// bilinear footprint's reach; gl/padded.h), so that the shader reads the texels EnvSampler reads.
gpu::Texture paddedPyramid(const std::vector<EnvMap>& pyramid, int maxLevel, int threads, int maxTextureSize) {
    const gpu::GlApi& g = gpu::gl();
    const int s0 = pyramid[0].faceWidth();
    int width = 0;
    for (int l = 0; l <= maxLevel; ++l) width += (s0 >> l) + 2;
    if (std::max(width, s0 + 2) > maxTextureSize)
        throw Error(Error::Kind::Unsupported, "specular (gpu): the source pyramid needs a texture " + std::to_string(width) +
                                                  " texels wide, over this GPU's limit of " + std::to_string(maxTextureSize) +
                                                  " (use --device cpu or a smaller --source-size)");
    gpu::Texture tex = gpu::makeTexture(GL_TEXTURE_2D_ARRAY);
    g.TextureStorage3D(tex.id(), 1, GL_RGBA32F, width, s0 + 2, 6);
    g.TextureParameteri(tex.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    g.TextureParameteri(tex.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gpu::PadOptions pad;
    pad.pad = 1;
    pad.rgba = true;
    pad.threads = threads;
    g.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    int x = 0;
    for (int l = 0; l <= maxLevel; ++l) {
        const EnvSampler sampler(pyramid[std::size_t(l)], Filter::Bilinear);
        const std::vector<float> texels = gpu::paddedTexels(sampler, pad);
        const int w = (s0 >> l) + 2;
        g.TextureSubImage3D(tex.id(), 0, x, 0, 0, w, w, 6, GL_RGBA, GL_FLOAT, texels.data());
        x += w;
    }
    gpu::checkGl("the source pyramid upload");
    return tex;
}

// The pyramid levels 0 .. maxLevel as the mip levels of a cube map texture (rows as stored:
// libenvmap's faces are OpenGL's, section 8.13, table 8.19), trilinear and seamless.
gpu::Texture cubePyramid(const std::vector<EnvMap>& pyramid, int maxLevel) {
    const gpu::GlApi& g = gpu::gl();
    gpu::Texture tex = gpu::makeTexture(GL_TEXTURE_CUBE_MAP);
    const int s0 = pyramid[0].faceWidth();
    g.TextureStorage2D(tex.id(), maxLevel + 1, GL_RGB32F, s0, s0);
    g.TextureParameteri(tex.id(), GL_TEXTURE_BASE_LEVEL, 0);
    g.TextureParameteri(tex.id(), GL_TEXTURE_MAX_LEVEL, maxLevel);
    g.TextureParameteri(tex.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    g.TextureParameteri(tex.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    g.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    for (int l = 0; l <= maxLevel; ++l) {
        const EnvMap& m = pyramid[std::size_t(l)];
        const int n = m.faceWidth();
        // A cube map's faces are the layers of TextureSubImage3D (OpenGL 4.5, section 8.6).
        g.TextureSubImage3D(tex.id(), l, 0, 0, 0, n, n, 6, GL_RGB, GL_FLOAT, m.storage().data());
    }
    gpu::checkGl("the source cube upload");
    return tex;
}

// The usage errors, before any context is asked for: the levels' roughness.
std::vector<double> checkedRoughness(const EnvMap& src, const SpecularOptions& o) {
    if (src.empty()) throw Error(Error::Kind::Usage, "specular (gpu): the source map is empty");
    if (o.method != PrefilterMethod::Importance)
        throw Error(Error::Kind::Usage, "specular (gpu): only filtered importance sampling runs on the GPU; the exact "
                                        "sum runs on the CPU (prefilterSpecular)");
    return specularRoughness(o);
}

GLuint prefilterProgram(gpu::Context& ctx, ibl::PyramidLookup lookup, double* compile) {
    gpu::ProgramDesc desc;
    desc.stages = {{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "ibl/prefilter.frag"}};
    desc.defines = {{"LOOKUP", lookup == ibl::PyramidLookup::Padded ? "0" : "1"}};
    return ctx.program(desc, compile);
}

// One level: the pattern into the storage buffer, a pass per face, the faces read back.
void drawLevel(gpu::Context& ctx, GLuint prog, GLuint pyramid, int sourceSize, double maxLod,
               const std::vector<ibl::LobeSample>& set, EnvMap& out, GpuTimings& t) {
    const gpu::GlApi& g = gpu::gl();
    const int size = out.faceWidth();
    auto tu = Clock::now();
    std::vector<float> pattern;
    pattern.reserve(set.size() * 4);
    for (const ibl::LobeSample& s : set)
        for (double v : {s.l.x, s.l.y, s.l.z, s.lod}) pattern.push_back(float(v));
    gpu::Buffer samples = gpu::makeBuffer();
    g.NamedBufferStorage(samples.id(), GLsizeiptr(std::max<std::size_t>(1, pattern.size()) * sizeof(float)),
                         pattern.empty() ? nullptr : pattern.data(), 0);
    gpu::Texture dst = gpu::makeTexture(GL_TEXTURE_2D_ARRAY);
    g.TextureStorage3D(dst.id(), 1, GL_RGBA32F, size, size, 6);
    gpu::Framebuffer fbo = gpu::makeFramebuffer();
    gpu::checkGl("the level's buffers");
    t.upload += since(tu);

    auto td = Clock::now();
    g.UseProgram(prog);
    g.BindVertexArray(ctx.emptyVertexArray());
    g.BindTextureUnit(0, pyramid);
    g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, samples.id());
    g.ProgramUniform1i(prog, g.GetUniformLocation(prog, "uSize"), size);
    g.ProgramUniform1i(prog, g.GetUniformLocation(prog, "uSourceSize"), sourceSize);
    g.ProgramUniform1f(prog, g.GetUniformLocation(prog, "uMaxLod"), float(maxLod));
    g.ProgramUniform1i(prog, g.GetUniformLocation(prog, "uSamples"), GLint(set.size()));
    t.passes += gpu::drawLayerPasses(fbo.id(), dst.id(), 6, size, size, prog, g.GetUniformLocation(prog, "uFace"),
                                     "the prefilter passes");
    g.Finish();
    t.draw += since(td);

    // Layers are faces, rows bottom-up = stored order (convertGpu).
    auto tr = Clock::now();
    Image& img = out.storage();
    g.GetTextureImage(dst.id(), 0, GL_RGB, GL_FLOAT, GLsizei(img.pixels().size() * sizeof(float)), img.data());
    gpu::checkGl("the level's read-back");
    t.readback += since(tr);
    g.UseProgram(0);
    g.BindVertexArray(0);
    g.BindTextureUnit(0, 0);
    g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, 0);
}

}  // namespace

SpecularChain ibl::prefilterSpecularGpu(GpuContext& context, const EnvMap& src, const SpecularOptions& o,
                                        PyramidLookup lookup, GpuTimings* timings) {
    const auto t0 = Clock::now();
    GpuTimings t;
    const std::vector<double> roughness = checkedRoughness(src, o);
    const int sourceSize = o.sourceSize ? o.sourceSize : o.size;

    auto tp = Clock::now();
    const EnvMap source = rgbCube(src, sourceSize, o.threads);
    const std::vector<EnvMap> pyramid = cubeMipPyramid(source);
    const double maxLod = coarsestLod(pyramid.size(), sourceSize);
    t.prepare = since(tp);

    gpu::Context& ctx = gpu::contextOf(context);
    gpu::Context::Current current(ctx);
    const gpu::GlApi& g = gpu::gl();
    gpu::checkGl("the start of a GPU prefilter");  // errors left by earlier users are theirs
    const GLuint prog = prefilterProgram(ctx, lookup, &t.compile);
    auto tu = Clock::now();
    const gpu::Texture pyramidTex = lookup == PyramidLookup::Padded
                                        ? paddedPyramid(pyramid, int(maxLod), o.threads, ctx.info().maxTextureSize)
                                        : cubePyramid(pyramid, int(maxLod));
    g.Finish();
    t.upload = since(tu);

    double total = 0, done = 0;
    for (std::size_t l = 0; l < roughness.size(); ++l) total += std::ldexp(1.0, -2 * int(l));
    std::vector<std::unique_ptr<EnvSampler>> samplers;  // the CPU's lookups of the pyramid (fastLevelSamples)
    SourceTexels texels;                                // with a target error: the exact sum's source
    SpecularChain chain;
    for (std::size_t l = 0; l < roughness.size(); ++l) {
        const auto tl = Clock::now();
        const int size = o.size >> l;
        SpecularLevel info;
        info.roughness = roughness[l];
        info.alpha = alphaOf(roughness[l], o.squareRoughness);
        info.size = size;
        EnvMap level(Format::Cube, size, 3, Grid::Cell);
        if (info.alpha <= 0) {
            // The mirror, on the CPU as prefilterSpecular makes it: the source resampled.
            level = size == sourceSize ? source : rgbCube(src, size, o.threads);
            info.device = Device::Cpu;
        } else {
            // The count as prefilterSpecular chooses it, on the CPU (with a target error, the
            // GPU's levels equal the CPU's to float rounding, so the CPU's probes stand for them).
            fastLevelSamples(info, o, source, pyramid, samplers, texels);
            drawLevel(ctx, prog, pyramidTex.id(), sourceSize, maxLod, lobeSamples(info.alpha, info.samples, o.lodBias, sourceSize),
                      level, t);
            info.device = Device::Gpu;
        }
        info.seconds = since(tl);
        chain.levels.push_back(std::move(level));
        chain.info.push_back(info);
        done += std::ldexp(1.0, -2 * int(l));
        if (o.progress && !o.progress(done / total)) throw Error(Error::Kind::Output, "cancelled");
    }
    t.total = since(t0);
    if (timings) *timings = t;
    return chain;
}

SpecularChain prefilterSpecularGpu(GpuContext& context, const EnvMap& src, const SpecularOptions& options,
                                   GpuTimings* timings) {
    return ibl::prefilterSpecularGpu(context, src, options, ibl::PyramidLookup::Padded, timings);
}

SpecularChain prefilterSpecularGpu(const EnvMap& src, const SpecularOptions& options, GpuTimings* timings) {
    checkedRoughness(src, options);  // usage errors before the shared context is made
    return gpu::onSharedContext(
        timings, [&](GpuContext& ctx, GpuTimings* t) { return prefilterSpecularGpu(ctx, src, options, t); });
}

}  // namespace envmap
