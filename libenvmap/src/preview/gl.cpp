// The GPU preview (docs/preview.md): the skybox first with depth writes off (drawn behind
// everything, the usual skybox technique), then the object, into an RGBA32F framebuffer that is read back bottom-up.
// Shaders: shaders/preview/{skybox,object}.{vert,frag}; the lookup is preview/lookup.glsl.
// Programs are variants by #define for the features this preview uses only.
#include "preview/preview_internal.h"

#include "envmap/error.h"
#include "envmap/parallel.h"
#include "gl/context.h"
#include "gl/padded.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <chrono>
#include <cmath>

namespace envmap::preview {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

class GpuRenderer final : public FrameRenderer {
public:
    explicit GpuRenderer(Scene& s) : s_(s), ctx_(gpu::contextOf(GpuContext::shared())) {
        gpu::Context::Current current(ctx_);
        try {
            init(s);
        } catch (...) {
            release();  // GL objects go while the context is current
            throw;
        }
    }

    ~GpuRenderer() override {
        gpu::Context::Current current(ctx_);
        release();
    }

private:
    void init(Scene& s) {
        const gpu::GlApi& g = gpu::gl();
        gpu::checkGl("the start of a GPU preview");
        const PreviewOptions& o = s.options;
        const int maxTex = ctx_.info().maxTextureSize;
        if (o.width > maxTex || o.height > maxTex || s.env.levels.front().faceWidth() > maxTex)
            throw Error(Error::Kind::Unsupported, "preview --device gpu: the image or the map exceeds this GPU's texture limit of " +
                                                      std::to_string(maxTex));
        env_ = upload(s.env, rim_, levelSize_);
        if (s.blend) env2_ = upload(s.env2, rim2_, levelSize_);
        const bool ggx = o.material == PreviewMaterial::Ggx, brdf = ggx && o.brdf == PreviewBrdf::SplitSum;
        if (ggx) {
            std::vector<Vec3d> rim;
            std::vector<std::pair<int, int>> sizes;
            spec_ = upload(s.spec, rim, sizes);
        }
        if (brdf) dfg_ = uploadChannels(s.dfg, 2);

        const std::string format = std::to_string(int(s.format)), blend = s.blend ? "1" : "0";
        gpu::ProgramDesc sky;
        sky.stages = {{GL_VERTEX_SHADER, "preview/skybox.vert"}, {GL_FRAGMENT_SHADER, "preview/skybox.frag"}};
        sky.defines = {{"FORMAT", format}, {"BLEND", blend}};
        gpu::ProgramDesc obj;
        obj.stages = {{GL_VERTEX_SHADER, "preview/object.vert"}, {GL_FRAGMENT_SHADER, "preview/object.frag"}};
        obj.defines = {{"FORMAT", format},
                       {"BLEND", blend},
                       {"OBJECT", std::to_string(int(s.analytic))},
                       {"MATERIAL", std::to_string(int(o.material))},
                       {"MASK", o.mask ? "1" : "0"},
                       {"DISPLACE", o.displacement ? "1" : "0"},
                       {"RIPPLE", o.ripple.enabled() ? "1" : "0"},
                       {"BRDF", brdf ? "1" : "0"}};
        double compile = 0;
        if (o.skybox) {
            skyProg_ = ctx_.program(sky, &compile);
            s.info.variants.push_back(sky.defines);
        }
        objProg_ = ctx_.program(obj, &compile);
        s.info.variants.push_back(obj.defines);
        s.info.compileSeconds = compile;
        s.info.renderer = ctx_.info().glRenderer;

        // Geometry: position, normal, uv, du, dv (14 floats).
        const Mesh& m = s.gpuMesh;
        std::vector<float> v;
        v.reserve(m.positions.size() * 14);
        for (std::size_t i = 0; i < m.positions.size(); ++i) {
            const Vec2f uv = m.uvs.empty() ? Vec2f(0.0f) : m.uvs[i];
            const Vec3f du = m.du.empty() ? Vec3f(0.0f) : m.du[i], dv = m.dv.empty() ? Vec3f(0.0f) : m.dv[i];
            const float a[14] = {m.positions[i].x, m.positions[i].y, m.positions[i].z, m.normals[i].x, m.normals[i].y,
                                 m.normals[i].z,   uv.x,             uv.y,             du.x,          du.y,
                                 du.z,             dv.x,             dv.y,             dv.z};
            v.insert(v.end(), a, a + 14);
        }
        vbo_ = gpu::makeBuffer();
        ebo_ = gpu::makeBuffer();
        vao_ = gpu::makeVertexArray();
        g.NamedBufferData(vbo_.id(), GLsizeiptr(v.size() * sizeof(float)), v.data(), GL_STATIC_DRAW);
        g.NamedBufferData(ebo_.id(), GLsizeiptr(m.indices.size() * sizeof(std::uint32_t)), m.indices.data(), GL_STATIC_DRAW);
        g.VertexArrayVertexBuffer(vao_.id(), 0, vbo_.id(), 0, 14 * sizeof(float));
        g.VertexArrayElementBuffer(vao_.id(), ebo_.id());
        const GLuint offsets[5] = {0, 3, 6, 8, 11}, sizes[5] = {3, 3, 2, 3, 3};
        for (GLuint a = 0; a < 5; ++a) {
            g.EnableVertexArrayAttrib(vao_.id(), a);
            g.VertexArrayAttribFormat(vao_.id(), a, GLint(sizes[a]), GL_FLOAT, GL_FALSE, offsets[a] * sizeof(float));
            g.VertexArrayAttribBinding(vao_.id(), a, 0);
        }
        indexCount_ = GLsizei(m.indices.size());
        if (o.mask) mask_ = uploadChannels(*o.mask, 1);
        if (o.displacement) displace_ = uploadChannels(*o.displacement, 1);

        color_ = gpu::makeTexture(GL_TEXTURE_2D);
        g.TextureStorage2D(color_.id(), 1, GL_RGBA32F, o.width, o.height);
        depth_ = gpu::makeRenderbuffer();
        g.NamedRenderbufferStorage(depth_.id(), GL_DEPTH_COMPONENT32F, o.width, o.height);
        fbo_ = gpu::makeFramebuffer();
        g.NamedFramebufferTexture(fbo_.id(), GL_COLOR_ATTACHMENT0, color_.id(), 0);
        g.NamedFramebufferRenderbuffer(fbo_.id(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_.id());
        gpu::checkFramebuffer(fbo_.id(), "the preview target");
        gpu::checkGl("the preview's uploads");
    }

    void release() {
        env_ = {};
        env2_ = {};
        spec_ = {};
        dfg_ = {};
        mask_ = {};
        displace_ = {};
        color_ = {};
        depth_ = {};
        fbo_ = {};
        vbo_ = {};
        ebo_ = {};
        vao_ = {};
    }

public:
    Image render(const PreviewFrame& frame, double* seconds) override {
        gpu::Context::Current current(ctx_);
        const gpu::GlApi& g = gpu::gl();
        const auto t0 = Clock::now();
        const PreviewOptions& o = s_.options;
        const Camera cam = makeCamera(o, frame);
        const double near = 0.05, far = o.camera.distance + 10.0;
        const glm::dmat4 proj = glm::perspective(glm::radians(o.camera.fov), cam.aspect, near, far);
        const glm::dmat4 view = glm::lookAt(cam.eye, Vec3d(0.0), Vec3d(0, 1, 0));
        const glm::mat4 viewProj(proj * view), viewProjRot(proj * glm::dmat4(glm::dmat3(view)));
        const float toEye[9] = {float(cam.right.x),    float(cam.right.y),    float(cam.right.z),
                                float(cam.up.x),       float(cam.up.y),       float(cam.up.z),
                                float(-cam.forward.x), float(-cam.forward.y), float(-cam.forward.z)};

        g.BindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_.id());
        g.Viewport(0, 0, o.width, o.height);
        g.Disable(GL_SCISSOR_TEST);
        g.Disable(GL_BLEND);
        g.Disable(GL_CULL_FACE);
        const float black[4] = {0, 0, 0, 1};
        const float one = 1.0f;
        g.ClearNamedFramebufferfv(fbo_.id(), GL_COLOR, 0, black);
        g.ClearNamedFramebufferfv(fbo_.id(), GL_DEPTH, 0, &one);
        g.Enable(GL_DEPTH_TEST);
        g.DepthFunc(GL_LESS);
        bindEnv(g);

        if (skyProg_) {
            setEnvUniforms(g, skyProg_);
            g.ProgramUniformMatrix4fv(skyProg_, loc(skyProg_, "uViewProjRot"), 1, GL_FALSE, glm::value_ptr(viewProjRot));
            g.ProgramUniform1f(skyProg_, loc(skyProg_, "uBlend"), float(frame.blend));
            g.DepthMask(GL_FALSE);  // the skybox: behind everything, writes no depth
            g.UseProgram(skyProg_);
            g.BindVertexArray(ctx_.emptyVertexArray());
            g.DrawArrays(GL_TRIANGLES, 0, 36);
            g.DepthMask(GL_TRUE);
        }

        const GLuint p = objProg_;
        setEnvUniforms(g, p);
        g.ProgramUniformMatrix4fv(p, loc(p, "uViewProj"), 1, GL_FALSE, glm::value_ptr(viewProj));
        g.ProgramUniformMatrix3fv(p, loc(p, "uToEye"), 1, GL_TRUE, toEye);
        g.ProgramUniform3f(p, loc(p, "uEye"), float(cam.eye.x), float(cam.eye.y), float(cam.eye.z));
        g.ProgramUniform1f(p, loc(p, "uLod"), float(s_.lod));
        g.ProgramUniform1f(p, loc(p, "uBlend"), float(frame.blend));
        g.ProgramUniform1f(p, loc(p, "uTime"), float(frame.time));
        g.ProgramUniform3f(p, loc(p, "uRipple"), float(o.ripple.amplitude), float(o.ripple.frequency), float(o.ripple.speed));
        g.ProgramUniform3f(p, loc(p, "uF0"), float(o.baseColor.x), float(o.baseColor.y), float(o.baseColor.z));
        g.ProgramUniform1f(p, loc(p, "uAmount"), float(o.displaceAmount));
        if (spec_) {
            g.ProgramUniform1i(p, loc(p, "uSpecLevels"), GLint(s_.spec.levels.size()));
            g.ProgramUniform1f(p, loc(p, "uRoughness"), float(o.roughness));
            g.ProgramUniform3f(p, loc(p, "uSpecF0"), float(o.specularF0.x), float(o.specularF0.y), float(o.specularF0.z));
            g.BindTextureUnit(4, spec_.id());
        }
        if (dfg_) g.BindTextureUnit(5, dfg_.id());
        if (mask_) g.BindTextureUnit(2, mask_.id());
        if (displace_) g.BindTextureUnit(3, displace_.id());
        g.UseProgram(p);
        g.BindVertexArray(vao_.id());
        g.DrawElements(GL_TRIANGLES, indexCount_, GL_UNSIGNED_INT, nullptr);
        gpu::checkGl("the preview's draws");

        std::vector<float> rgba(std::size_t(o.width) * o.height * 4);
        g.PixelStorei(GL_PACK_ALIGNMENT, 4);
        g.GetTextureImage(color_.id(), 0, GL_RGBA, GL_FLOAT, GLsizei(rgba.size() * sizeof(float)), rgba.data());
        gpu::checkGl("the preview's read-back");
        Image img(o.width, o.height, 3);
        for (int y = 0; y < o.height; ++y) {
            const float* src = rgba.data() + std::size_t(o.height - 1 - y) * o.width * 4;  // GL rows go up
            float* dst = img.at(0, y);
            for (int x = 0; x < o.width; ++x)
                for (int k = 0; k < 3; ++k) dst[x * 3 + k] = src[x * 4 + k];
        }
        if (seconds) *seconds = since(t0);
        return img;
    }

private:
    static GLint loc(GLuint prog, const char* name) { return gpu::gl().GetUniformLocation(prog, name); }

    gpu::Texture upload(const EnvChain& chain, std::vector<Vec3d>& rim, std::vector<std::pair<int, int>>& levelSize) {
        const gpu::GlApi& g = gpu::gl();
        const EnvMap& base = chain.levels.front();
        const int levels = int(chain.levels.size()), faces = base.faceCount();
        const bool cube = isGlCubeTexture(base.format());
        gpu::Texture t = gpu::makeTexture(cube ? GL_TEXTURE_CUBE_MAP : GL_TEXTURE_2D_ARRAY);
        // Cube: the levels are mip levels. 2D formats: layer k * faces + f holds face f of
        // level k with a one-texel border (lookup.glsl, faceLookup), no mip levels.
        const int bw = base.faceWidth() + 2, bh = base.faceHeight() + 2;
        if (cube) g.TextureStorage2D(t.id(), levels, GL_RGBA32F, base.faceWidth(), base.faceHeight());
        else {
            g.TextureStorage3D(t.id(), 1, GL_RGBA32F, bw, bh, faces * levels);
            const float zero[4] = {0, 0, 0, 0};
            g.ClearTexImage(t.id(), 0, GL_RGBA, GL_FLOAT, zero);
        }
        levelSize.clear();
        for (int k = 0; k < levels; ++k) {
            const EnvMap& m = chain.levels[std::size_t(k)];
            const EnvSampler& sm = *chain.samplers[std::size_t(k)];
            levelSize.push_back({m.faceWidth(), m.faceHeight()});
            // Every face texel as EnvSampler::fetch reads it (guard values outside a disk),
            // non-finite values as 0 (the sampler's repair), RGBA (grey maps replicated, as
            // EnvChain::lookup reads them).
            gpu::PadOptions pad;
            pad.pad = cube ? 0 : 1;
            pad.rgba = true;
            pad.zeroNonFinite = true;
            pad.threads = s_.options.threads;
            if (cube) gpu::uploadPadded(t.id(), k, 0, sm, pad);
            else gpu::uploadPadded(t.id(), 0, k * faces, sm, pad);
            float r[4] = {0, 0, 0, 0};
            if (seamsOf(m.format()) == Seams::DiskRimPoint) {
                sm.sampleFace(0, 1.0, 0.5, r);  // the rim value (EnvSampler blends to it)
                if (m.channels() < 3) r[1] = r[2] = r[0];
            }
            rim.push_back(Vec3d(r[0], r[1], r[2]));
        }
        g.TextureParameteri(t.id(), GL_TEXTURE_BASE_LEVEL, 0);
        g.TextureParameteri(t.id(), GL_TEXTURE_MAX_LEVEL, cube ? levels - 1 : 0);
        g.TextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, cube ? GL_LINEAR_MIPMAP_NEAREST : GL_LINEAR);
        g.TextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        g.TextureParameteri(t.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        g.TextureParameteri(t.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        g.TextureParameteri(t.id(), GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
        gpu::checkGl("the preview's environment upload");
        return t;
    }

    // The first `n` channels (1 or 2) of `img` as an R32F or RG32F texture, nearest texels:
    // masks and displacement (1), the DFG table's A and B (2, read by texelFetch in object.frag).
    gpu::Texture uploadChannels(const Image& img, int n) {
        const gpu::GlApi& g = gpu::gl();
        std::vector<float> v(img.pixelCount() * std::size_t(n));
        for (std::size_t i = 0; i < img.pixelCount(); ++i)
            for (std::size_t k = 0; k < std::size_t(n); ++k)
                v[i * std::size_t(n) + k] = img.data()[i * std::size_t(img.channels()) + k];
        gpu::Texture t = gpu::makeTexture(GL_TEXTURE_2D);
        g.TextureStorage2D(t.id(), 1, n == 1 ? GL_R32F : GL_RG32F, img.width(), img.height());
        g.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
        g.TextureSubImage2D(t.id(), 0, 0, 0, img.width(), img.height(), n == 1 ? GL_RED : GL_RG, GL_FLOAT, v.data());
        g.TextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        g.TextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        return t;
    }

    void bindEnv(const gpu::GlApi& g) {
        g.BindTextureUnit(0, env_.id());
        if (env2_) g.BindTextureUnit(1, env2_.id());
    }

    void setEnvUniforms(const gpu::GlApi& g, GLuint p) {
        g.ProgramUniform1i(p, loc(p, "uLevels"), GLint(s_.env.levels.size()));
        for (std::size_t k = 0; k < levelSize_.size(); ++k) {
            const std::string a = "uLevelSize[" + std::to_string(k) + "]";
            g.ProgramUniform2i(p, loc(p, a.c_str()), levelSize_[k].first, levelSize_[k].second);
        }
        for (std::size_t k = 0; k < rim_.size(); ++k) {
            const std::string a = "uRim[" + std::to_string(k) + "]";
            g.ProgramUniform4f(p, loc(p, a.c_str()), float(rim_[k].x), float(rim_[k].y), float(rim_[k].z), 1.0f);
        }
        for (std::size_t k = 0; k < rim2_.size(); ++k) {
            const std::string a = "uRim2[" + std::to_string(k) + "]";
            g.ProgramUniform4f(p, loc(p, a.c_str()), float(rim2_[k].x), float(rim2_[k].y), float(rim2_[k].z), 1.0f);
        }
    }

    Scene& s_;
    gpu::Context& ctx_;
    GLuint skyProg_ = 0, objProg_ = 0;
    gpu::Texture env_, env2_, spec_, dfg_, mask_, displace_, color_;
    std::vector<Vec3d> rim_, rim2_;
    std::vector<std::pair<int, int>> levelSize_;  // the same for both maps
    gpu::Renderbuffer depth_;
    gpu::Framebuffer fbo_;
    gpu::Buffer vbo_, ebo_;
    gpu::VertexArray vao_;
    GLsizei indexCount_ = 0;
};

}  // namespace

std::unique_ptr<FrameRenderer> makeGpuRenderer(Scene& scene) { return std::make_unique<GpuRenderer>(scene); }

}  // namespace envmap::preview
