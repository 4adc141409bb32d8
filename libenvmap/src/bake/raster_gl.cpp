// The raster baker: six 90-degree perspective cameras at the probe, one per cube face, whose
// pixel centres are exactly the texel (or stratum) centres of cube::toDirection; depth test;
// supersampling by rendering n x n pixels per texel (spp = n^2) and averaging them on the
// CPU, so that every sample direction is the one the Embree baker traces.
//
// Shaders: shaders/bake/raster.{vert,geom,frag} with the shading model of
// shaders/bake/shading.glsl (mirror of bake/shading.h); variants only for what the scene has
// (LIGHTS, TEXTURES). Pixels that no surface covers keep alpha 0 and get the background on
// the CPU through the same EnvSampler lookup as the ray tracer's misses.
#include "bake/bakers.h"
#include "bake/shading.h"

#include "envmap/error.h"
#include "envmap/gpu.h"
#include "gl/context.h"

#include <chrono>
#include <cmath>

namespace envmap::baking {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The camera of cube face `face`: its axis ma (the face centre) and the directions sc, tc in
// which u and v grow, so that cube::toCubePoint(face, u, v) = ma + (2u - 1) sc + (2v - 1) tc.
// Taken from toCubePoint itself (exact: the components are 0 and +-1).
struct FaceRows { Vec3f sc, tc, ma; };
FaceRows faceRows(int face) {
    const auto p = [face](double u, double v) { return cube::toCubePoint(face, u, v); };
    return {Vec3f((p(1, 0.5) - p(0, 0.5)) * 0.5), Vec3f((p(0.5, 1) - p(0.5, 0)) * 0.5), Vec3f(p(0.5, 0.5))};
}

GLenum wrapOf(TextureWrap w) {
    return w == TextureWrap::Clamp ? GL_CLAMP_TO_EDGE : w == TextureWrap::Mirror ? GL_MIRRORED_REPEAT : GL_REPEAT;
}

// The program: variants only for what the scene has.
GLuint rasterProgram(gpu::Context& ctx, bool lit, bool textured) {
    gpu::ProgramDesc desc;
    desc.stages = {{GL_VERTEX_SHADER, "bake/raster.vert"},
                   {GL_GEOMETRY_SHADER, "bake/raster.geom"},
                   {GL_FRAGMENT_SHADER, "bake/raster.frag"}};
    desc.defines = {{"LIGHTS", lit ? "1" : "0"}, {"TEXTURES", textured ? "1" : "0"}};
    return ctx.program(desc);
}

bool hasTextures(const Scene& scene) {
    for (const auto& m : scene.materials)
        for (int t : {m.baseColorTexture, m.emissiveTexture})
            if (t >= 0 && scene.textures[std::size_t(t)].image) return true;
    return false;
}

struct Draw {
    std::size_t first, count;
    int material;
};

// The scene on the GPU: one interleaved vertex buffer (position, normal, uv), one index
// buffer, the lights, the textures.
struct SceneBuffers {
    gpu::Buffer vbo = gpu::makeBuffer(), ebo = gpu::makeBuffer(), lights = gpu::makeBuffer();
    gpu::VertexArray vao = gpu::makeVertexArray();
    std::vector<Draw> draws;
    std::vector<gpu::Texture> textures;
};

void uploadGeometry(const Scene& scene, SceneBuffers& b) {
    const gpu::GlApi& g = gpu::gl();
    std::vector<float> vertices;
    std::vector<std::uint32_t> indices;
    for (const auto& m : scene.meshes) {
        const std::uint32_t base = std::uint32_t(vertices.size() / 8);
        for (std::size_t i = 0; i < m.positions.size(); ++i) {
            const Vec2f uv = m.uvs.empty() ? Vec2f(0.0f) : m.uvs[i];
            const float v[8] = {m.positions[i].x, m.positions[i].y, m.positions[i].z, m.normals[i].x,
                                m.normals[i].y,   m.normals[i].z,   uv.x,             uv.y};
            vertices.insert(vertices.end(), v, v + 8);
        }
        b.draws.push_back({indices.size(), m.indices.size(), m.material});
        for (std::uint32_t i : m.indices) indices.push_back(base + i);
    }
    if (vertices.empty()) return;
    g.NamedBufferData(b.vbo.id(), GLsizeiptr(vertices.size() * sizeof(float)), vertices.data(), GL_STATIC_DRAW);
    g.NamedBufferData(b.ebo.id(), GLsizeiptr(indices.size() * sizeof(std::uint32_t)), indices.data(), GL_STATIC_DRAW);
    g.VertexArrayVertexBuffer(b.vao.id(), 0, b.vbo.id(), 0, 8 * sizeof(float));
    g.VertexArrayElementBuffer(b.vao.id(), b.ebo.id());
    const GLuint offsets[3] = {0, 3, 6}, sizes[3] = {3, 3, 2};
    for (GLuint a = 0; a < 3; ++a) {
        g.EnableVertexArrayAttrib(b.vao.id(), a);
        g.VertexArrayAttribFormat(b.vao.id(), a, GLint(sizes[a]), GL_FLOAT, GL_FALSE, offsets[a] * sizeof(float));
        g.VertexArrayAttribBinding(b.vao.id(), a, 0);
    }
}

void uploadLights(const Scene& scene, SceneBuffers& b) {
    std::vector<float> l;
    for (const auto& s : scene.lights) {
        const bool point = s.type == LightType::Point;
        const Vec3f p = point ? s.position : s.direction;
        const float v[8] = {s.color.x, s.color.y, s.color.z, point ? 1.0f : 0.0f, p.x, p.y, p.z, 0.0f};
        l.insert(l.end(), v, v + 8);
    }
    gpu::gl().NamedBufferData(b.lights.id(), GLsizeiptr(l.size() * sizeof(float)), l.data(), GL_STATIC_DRAW);
}

// Textures: linear RGBA float, GL_LINEAR without mipmaps (bake/shading.h sampleTexture).
void uploadTextures(const Scene& scene, SceneBuffers& b) {
    const gpu::GlApi& g = gpu::gl();
    b.textures.resize(scene.textures.size());
    for (std::size_t i = 0; i < scene.textures.size(); ++i) {
        const SceneTexture& t = scene.textures[i];
        if (!t.image) continue;
        b.textures[i] = gpu::makeTexture(GL_TEXTURE_2D);
        const GLuint id = b.textures[i].id();
        g.TextureStorage2D(id, 1, GL_RGBA32F, t.image->width(), t.image->height());
        g.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
        g.TextureSubImage2D(id, 0, 0, 0, t.image->width(), t.image->height(), GL_RGBA, GL_FLOAT, t.image->data());
        g.TextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        g.TextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        g.TextureParameteri(id, GL_TEXTURE_WRAP_S, GLint(wrapOf(t.wrapU)));
        g.TextureParameteri(id, GL_TEXTURE_WRAP_T, GLint(wrapOf(t.wrapV)));
    }
}

// Targets: a 6-layer RGBA32F colour array and a float depth buffer, S x S.
struct Targets {
    gpu::Texture color = gpu::makeTexture(GL_TEXTURE_2D_ARRAY);
    gpu::Renderbuffer depth = gpu::makeRenderbuffer();
    gpu::Framebuffer fbo = gpu::makeFramebuffer();
    explicit Targets(GLsizei S) {
        const gpu::GlApi& g = gpu::gl();
        g.TextureStorage3D(color.id(), 1, GL_RGBA32F, S, S, 6);
        g.NamedRenderbufferStorage(depth.id(), GL_DEPTH_COMPONENT32F, S, S);
        g.NamedFramebufferRenderbuffer(fbo.id(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth.id());
        gpu::checkGl("the raster bake's targets");
    }
};

// The projection's depth terms (A, B): the near plane of the options, the far plane beyond
// the scene's farthest corner.
Vec2f depthTerms(const Scene& scene, const BakeOptions& o) {
    const Vec3d bmin = scene.boundsMin(), bmax = scene.boundsMax();
    double far = 1.0;
    if (bmin.x <= bmax.x)
        for (int k = 0; k < 8; ++k) {
            const Vec3d c(k & 1 ? bmax.x : bmin.x, k & 2 ? bmax.y : bmin.y, k & 4 ? bmax.z : bmin.z);
            far = std::max(far, 2.0 * glm::length(c - o.position));
        }
    const double near = o.nearPlane;
    far = std::max(far, 4.0 * near);
    return {float((far + near) / (far - near)), float(-2.0 * far * near / (far - near))};
}

// The material's uniforms and textures for one draw.
void bindMaterial(GLuint prog, const Scene& scene, const SceneBuffers& b, int material, bool textured) {
    const gpu::GlApi& g = gpu::gl();
    Vec3f base(1.0f), emissive(0.0f);
    int baseTex = -1, emissiveTex = -1;
    if (material >= 0) {
        const SceneMaterial& m = scene.materials[std::size_t(material)];
        base = m.baseColor;
        emissive = m.emissive;
        baseTex = m.baseColorTexture;
        emissiveTex = m.emissiveTexture;
    }
    g.ProgramUniform3f(prog, g.GetUniformLocation(prog, "uBaseColor"), base.x, base.y, base.z);
    g.ProgramUniform3f(prog, g.GetUniformLocation(prog, "uEmissive"), emissive.x, emissive.y, emissive.z);
    if (!textured) return;
    const bool hb = baseTex >= 0 && b.textures[std::size_t(baseTex)];
    const bool he = emissiveTex >= 0 && b.textures[std::size_t(emissiveTex)];
    g.ProgramUniform1i(prog, g.GetUniformLocation(prog, "uHasBaseTexture"), hb ? 1 : 0);
    g.ProgramUniform1i(prog, g.GetUniformLocation(prog, "uHasEmissiveTexture"), he ? 1 : 0);
    g.BindTextureUnit(0, hb ? b.textures[std::size_t(baseTex)].id() : 0);
    g.BindTextureUnit(1, he ? b.textures[std::size_t(emissiveTex)].id() : 0);
}

// Draws the six faces (n x n pixels per texel) and reads them back, RGBA per pixel.
std::vector<float> drawFaces(const BakeJob& job, GLuint prog, const SceneBuffers& b, const Targets& targets, bool lit,
                             bool textured) {
    const BakeOptions& o = job.options;
    const Scene& scene = job.scene;
    const gpu::GlApi& g = gpu::gl();
    const int size = o.size;
    const GLsizei S = GLsizei(size * job.samplesPerAxis);
    const Vec2f depth = depthTerms(scene, o);
    const float scale = o.grid == Grid::Node ? float(double(size) / double(size - 1)) : 1.0f;
    auto loc = [&](const char* name) { return g.GetUniformLocation(prog, name); };
    g.UseProgram(prog);
    g.BindVertexArray(b.vao.id());
    g.ProgramUniform3f(prog, loc("uProbe"), float(o.position.x), float(o.position.y), float(o.position.z));
    g.ProgramUniform1f(prog, loc("uScale"), scale);
    g.ProgramUniform2f(prog, loc("uDepth"), depth.x, depth.y);
    g.ProgramUniform3f(prog, loc("uAmbient"), job.ambient.x, job.ambient.y, job.ambient.z);
    if (lit) {
        g.ProgramUniform1i(prog, loc("uLightCount"), GLint(scene.lights.size()));
        g.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, b.lights.id());
    }
    g.Enable(GL_DEPTH_TEST);
    g.DepthFunc(GL_LESS);
    g.DepthMask(GL_TRUE);
    g.Disable(GL_CULL_FACE);
    g.Disable(GL_BLEND);
    g.Disable(GL_SCISSOR_TEST);
    g.Viewport(0, 0, S, S);
    g.BindFramebuffer(GL_DRAW_FRAMEBUFFER, targets.fbo.id());
    const float clear[4] = {0, 0, 0, 0};
    const float one = 1.0f;
    for (int face = 0; face < 6; ++face) {
        g.NamedFramebufferTextureLayer(targets.fbo.id(), GL_COLOR_ATTACHMENT0, targets.color.id(), 0, face);
        if (face == 0) gpu::checkFramebuffer(targets.fbo.id(), "the raster bake target");
        g.ClearNamedFramebufferfv(targets.fbo.id(), GL_COLOR, 0, clear);
        g.ClearNamedFramebufferfv(targets.fbo.id(), GL_DEPTH, 0, &one);
        const FaceRows r = faceRows(face);
        g.ProgramUniform3f(prog, loc("uSc"), r.sc.x, r.sc.y, r.sc.z);
        g.ProgramUniform3f(prog, loc("uTc"), r.tc.x, r.tc.y, r.tc.z);
        g.ProgramUniform3f(prog, loc("uMa"), r.ma.x, r.ma.y, r.ma.z);
        for (const Draw& d : b.draws) {
            bindMaterial(prog, scene, b, d.material, textured);
            g.DrawElements(GL_TRIANGLES, GLsizei(d.count), GL_UNSIGNED_INT,
                           reinterpret_cast<const void*>(d.first * sizeof(std::uint32_t)));
        }
        if (o.progress && !o.progress(0.8 * (face + 1) / 6.0)) {
            g.BindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
            throw Error(Error::Kind::Output, "bake cancelled");
        }
    }
    g.BindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    gpu::checkGl("the raster bake's draws");
    std::vector<float> pixels(std::size_t(S) * std::size_t(S) * 6 * 4);
    g.GetTextureImage(targets.color.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(pixels.size() * sizeof(float)), pixels.data());
    gpu::checkGl("the raster bake's read-back");
    g.UseProgram(0);
    g.BindVertexArray(0);
    g.BindTextureUnit(0, 0);
    g.BindTextureUnit(1, 0);
    g.Disable(GL_DEPTH_TEST);
    return pixels;
}

// Averages the n x n pixels of each texel; uncovered pixels see the background along their
// own (stratum-centre) direction, as the ray tracer's misses do.
EnvMap resolve(const BakeJob& job, const std::vector<float>& pixels) {
    const BakeOptions& o = job.options;
    const int size = o.size, n = job.samplesPerAxis;
    const std::size_t S = std::size_t(size) * std::size_t(n);
    const Background background(job.scene);
    EnvMap out(Format::Cube, size, 3, o.grid);
    std::int64_t back = 0, miss = 0;
    for (int face = 0; face < 6; ++face) {
        const float* layer = pixels.data() + std::size_t(face) * S * S * 4;
        ImageView fv = out.face(face);
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                Vec3d sum(0.0);
                for (int sy = 0; sy < n; ++sy)
                    for (int sx = 0; sx < n; ++sx) {
                        const float* p = layer + (std::size_t(y * n + sy) * S + std::size_t(x * n + sx)) * 4;
                        if (p[3] == 0.0f) {
                            ++miss;
                            const double u = sampleCoord(o.grid, x, size, sx, n), v = sampleCoord(o.grid, y, size, sy, n);
                            sum += Vec3d(background(glm::normalize(cube::toCubePoint(face, u, v))));
                        } else {
                            if (p[3] > 1.5f) ++back;
                            sum += Vec3d(p[0], p[1], p[2]);
                        }
                    }
                float* px = fv.at(x, y);
                for (int k = 0; k < 3; ++k) px[k] = float(sum[k] / double(n * n));
            }
    }
    job.report.backfaceSamples = back;
    job.report.missSamples = miss;
    return out;
}

}  // namespace

bool rasterAvailable(std::string* why) {
    const GpuInfo info = gpuInfo();
    if (!info.available && why) *why = info.reason;
    return info.available;
}

EnvMap bakeRaster(const BakeJob& job) {
    const BakeOptions& o = job.options;
    const Scene& scene = job.scene;
    const auto t0 = Clock::now();
    gpu::Context& ctx = gpu::contextOf(GpuContext::shared());
    gpu::Context::Current current(ctx);
    gpu::checkGl("the start of a raster bake");

    const long long S = (long long)o.size * job.samplesPerAxis;
    if (S > ctx.info().maxTextureSize)
        throw Error(Error::Kind::Unsupported, "bake (raster): size x sqrt(spp) = " + std::to_string(S) +
                                                  " exceeds this GPU's texture limit of " +
                                                  std::to_string(ctx.info().maxTextureSize));
    const bool textured = hasTextures(scene), lit = !scene.lights.empty();
    const GLuint prog = rasterProgram(ctx, lit, textured);
    SceneBuffers buffers;
    uploadGeometry(scene, buffers);
    if (lit) uploadLights(scene, buffers);
    if (textured) uploadTextures(scene, buffers);
    else buffers.textures.resize(scene.textures.size());
    gpu::checkGl("the raster bake's uploads");
    const Targets targets{GLsizei(S)};
    job.report.setupSeconds = since(t0);

    const auto t1 = Clock::now();
    const std::vector<float> pixels = drawFaces(job, prog, buffers, targets, lit, textured);
    EnvMap out = resolve(job, pixels);
    if (o.progress) o.progress(1.0);
    BakeReport& rep = job.report;
    rep.renderSeconds = since(t1);
    rep.framesPerSecond = rep.renderSeconds > 0 ? 1.0 / rep.renderSeconds : 0.0;
    rep.device = "gpu (" + ctx.info().glRenderer + ")";
    return out;
}

}  // namespace envmap::baking
