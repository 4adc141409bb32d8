// Preview: option names, frames, the tone curves, the prefiltered chain and the preparation
// both renderers share (docs/preview.md).
#include "preview/preview_internal.h"

#include "envmap/convert.h"
#include "envmap/error.h"
#include "envmap/ibl.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace envmap {

PreviewFrame previewFrame(int index, int frames, bool turntable) {
    PreviewFrame f;
    if (frames < 1) frames = 1;
    f.yawOffset = turntable ? 360.0 * index / frames : 0.0;
    f.time = index / 24.0;
    f.blend = frames == 1 ? 0.5 : 0.5 * (1.0 - std::cos(kPi<double> * index / (frames - 1)));
    return f;
}

float toneCurve(float x, ToneCurve curve) {
    if (!(x > 0.0f)) return 0.0f;  // negative and NaN
    switch (curve) {
        case ToneCurve::Clamp: return x;
        case ToneCurve::Reinhard: return x / (1.0f + x);
        case ToneCurve::Aces: {
            const float y = (x * (2.51f * x + 0.03f)) / (x * (2.43f * x + 0.59f) + 0.14f);
            return std::clamp(y, 0.0f, 1.0f);
        }
    }
    return x;
}

void toneMap(Image& image, double exposure, ToneCurve curve) {
    const float scale = float(std::exp2(exposure));
    const int c = image.channels(), cc = std::min(c, 3);
    float* p = image.data();
    for (std::size_t i = 0; i < image.pixelCount(); ++i, p += c)
        for (int k = 0; k < cc; ++k) p[k] = toneCurve(p[k] * scale, curve);
}

namespace preview {

void validate(const PreviewOptions& o) {
    auto usage = [](const std::string& m) { throw Error(Error::Kind::Usage, "preview: " + m); };
    if (o.width < 1 || o.height < 1 || o.width > 16384 || o.height > 16384)
        usage("--size must be between 1x1 and 16384x16384, got " + std::to_string(o.width) + "x" + std::to_string(o.height));
    const PreviewCamera& c = o.camera;
    if (!std::isfinite(c.yaw) || !(c.pitch >= -89.0 && c.pitch <= 89.0))
        usage("--camera: pitch must lie in [-89, 89] degrees (and yaw be finite)");
    if (!(c.distance > 1.1 && c.distance < 1e4))
        usage("--camera: the distance must exceed 1.1 (the object has radius 1), got " + std::to_string(c.distance));
    if (!(c.fov > 0.0 && c.fov < 170.0)) usage("--fov must lie in (0, 170) degrees");
    if (!(o.roughness >= 0.0 && o.roughness <= 1.0)) usage("the glossy roughness must lie in [0, 1]");
    for (int k = 0; k < 3; ++k)
        if (!(o.baseColor[k] >= 0.0 && o.baseColor[k] <= 1.0)) usage("the Fresnel base colour must lie in [0, 1]");
    for (int k = 0; k < 3; ++k)
        if (!(o.specularF0[k] >= 0.0 && o.specularF0[k] <= 1.0)) usage("the ggx F0 must lie in [0, 1]");
    if (o.specularSize != 0 && (o.specularSize < 4 || o.specularSize > 4096 || (o.specularSize & (o.specularSize - 1)) != 0))
        usage("the ggx chain's size must be a power of two in [4, 4096], got " + std::to_string(o.specularSize));
    if (o.material != PreviewMaterial::Ggx && (o.specular || o.specularSize != 0 || o.brdf != PreviewBrdf::None))
        usage("a specular chain, its size and the split-sum BRDF belong to the ggx material");
    if (o.specular && o.specularSize != 0) usage("a given specular chain has its own size");
    if (!std::isfinite(o.displaceAmount)) usage("--amount must be finite");
    if (!std::isfinite(o.ripple.amplitude) || !std::isfinite(o.ripple.frequency) || !std::isfinite(o.ripple.speed))
        usage("--ripple values must be finite");
    if (o.object == PreviewObject::Mesh && o.meshPath.empty()) usage("a mesh object needs a file");
    if (o.mask && o.mask->empty()) usage("the mask image is empty");
    if (o.displacement && o.displacement->empty()) usage("the displacement image is empty");
}

Camera makeCamera(const PreviewOptions& o, const PreviewFrame& f) {
    const double yaw = glm::radians(o.camera.yaw + f.yawOffset), pitch = glm::radians(o.camera.pitch);
    Camera c;
    c.eye = o.camera.distance * Vec3d(std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch));
    c.forward = glm::normalize(-c.eye);
    c.right = glm::normalize(glm::cross(c.forward, Vec3d(0, 1, 0)));
    c.up = glm::cross(c.right, c.forward);
    c.tanHalfFov = std::tan(glm::radians(o.camera.fov) * 0.5);
    c.aspect = double(o.width) / double(o.height);
    c.width = o.width;
    c.height = o.height;
    return c;
}

int chainLevels(Format f, int size) {
    // Down to the format's smallest level; a size the format cannot have ends the chain.
    return visit(f, [&](auto m) {
        using M = decltype(m);
        int levels = 1;
        while (levels < shared::PREVIEW_MAX_LEVELS) {
            const int s = size >> levels;
            if (s < M::smallestLevel || !M::validSize(s)) break;
            ++levels;
        }
        return levels;
    });
}

double nominalTexelAngle(Format f, int size) {
    return visit(f, [&](auto m) { return decltype(m)::centreTexelAngle(size); });
}

double lodForRoughness(double roughness, double texelAngle, int levels) {
    if (!(roughness > 0.0) || levels <= 1) return 0.0;
    const double lobe = roughness * kPi<double> / 2.0;
    return std::clamp(std::log2(lobe / texelAngle), 0.0, double(levels - 1));
}

double lodForLevelRoughness(const std::vector<double>& r, double roughness) {
    if (r.size() < 2 || !(roughness > r.front())) return 0.0;
    const std::size_t last = r.size() - 1;
    if (roughness >= r[last]) return double(last);
    std::size_t k = 0;
    while (k + 1 < last && roughness >= r[k + 1]) ++k;
    return double(k) + (roughness - r[k]) / (r[k + 1] - r[k]);
}

void buildSpecularChain(EnvChain& env, const SpecularChain& chain, int threads) {
    auto usage = [](const std::string& m) { throw Error(Error::Kind::Usage, "preview: the specular chain " + m); };
    if (chain.levels.empty()) usage("has no levels");
    if (chain.info.size() != chain.levels.size()) usage("needs one roughness per level");
    if (int(chain.levels.size()) > shared::PREVIEW_MAX_LEVELS)
        usage("has " + std::to_string(chain.levels.size()) + " levels, at most " + std::to_string(shared::PREVIEW_MAX_LEVELS));
    const int n0 = chain.levels.front().size();
    for (std::size_t l = 0; l < chain.levels.size(); ++l) {
        const EnvMap& m = chain.levels[l];
        const double r = chain.info[l].roughness;
        if (m.format() != Format::Cube || m.size() != n0 >> l || m.size() < 1)
            usage("level " + std::to_string(l) + " is not a cube of face " + std::to_string(n0 >> l));
        if (m.channels() != chain.levels.front().channels()) usage("levels differ in their channels");
        if (!(r >= 0.0 && r <= 1.0)) usage("level " + std::to_string(l) + ": roughness " + std::to_string(r) + " is outside [0, 1]");
        if (l > 0 && !(r > chain.info[l - 1].roughness))
            usage("level " + std::to_string(l) + ": the roughness must increase from level to level");
    }
    env.levels.clear();
    env.samplers.clear();
    for (const EnvMap& m : chain.levels) {
        if (m.grid() == Grid::Cell && m.convention() == Convention::OpenGl) {
            env.levels.push_back(m);
            continue;
        }
        ConvertOptions co;  // node-grid texels, or another convention's, brought into libenvmap's cell grid and frame
        co.to = Format::Cube;
        co.size = m.size();
        co.grid = Grid::Cell;
        co.threads = threads;
        env.levels.push_back(convert(m, co));
    }
    for (const EnvMap& m : env.levels) env.samplers.push_back(std::make_unique<EnvSampler>(m, Filter::Bilinear, true));
    env.texelAngle = nominalTexelAngle(Format::Cube, n0);
}

void buildChain(EnvChain& chain, const EnvMap& map, int levels, int threads) {
    chain.levels.clear();
    chain.samplers.clear();
    chain.levels.reserve(std::size_t(levels));
    // Sampled in libenvmap's frame: a map in another convention is brought into it first.
    if (map.grid() == Grid::Cell && map.convention() == Convention::OpenGl) {
        chain.levels.push_back(map);
    } else {
        ConvertOptions co;
        co.to = map.format();
        co.size = map.size();
        co.grid = Grid::Cell;
        co.threads = threads;
        chain.levels.push_back(convert(map, co));
    }
    for (int k = 1; k < levels; ++k) {
        ConvertOptions co;
        co.to = map.format();
        co.size = map.size() >> k;
        co.filter = Filter::Area;
        co.threads = threads;
        chain.levels.push_back(convert(chain.levels.front(), co));
    }
    for (const EnvMap& m : chain.levels) chain.samplers.push_back(std::make_unique<EnvSampler>(m, Filter::Bilinear, true));
    chain.texelAngle = nominalTexelAngle(map.format(), map.size());
}

Vec3d EnvChain::lookup(const Vec3d& d, double lod) const {
    const int c = channels();
    float v[4];
    auto one = [&](int k) {
        samplers[std::size_t(k)]->sample(d, v);
        return c >= 3 ? Vec3d(v[0], v[1], v[2]) : Vec3d(v[0]);
    };
    const int last = int(samplers.size()) - 1;
    const int k0 = std::clamp(int(std::floor(lod)), 0, last);
    const double f = std::clamp(lod - k0, 0.0, 1.0);
    if (f == 0.0 || k0 == last) return one(k0);
    return (1.0 - f) * one(k0) + f * one(k0 + 1);
}

namespace {

EnvMap converted(const EnvMap& src, Format to, int size, int threads) {
    ConvertOptions co;
    co.to = to;
    co.size = size;
    co.threads = threads;
    return convert(src, co);
}

void prepare(Scene& s, const EnvMap& env, const PreviewOptions& o, PreviewDevice device, const EnvMap* blend) {
    validate(o);
    if (env.empty()) throw Error(Error::Kind::Usage, "preview: the environment map is empty");
    s.options = o;
    s.info.device = device;
    const bool matcap = o.material == PreviewMaterial::Matcap;
    const EnvMap* base = &env;
    EnvMap tmp;
    if (matcap && env.format() != Format::Sphere) {
        tmp = converted(env, Format::Sphere, defaultSize(env.format(), env.size(), Format::Sphere), o.threads);
        base = &tmp;
        s.info.notes.push_back("matcap: the " + std::string(toString(env.format())) + " map was converted to a " +
                               std::to_string(tmp.size()) + " sphere map");
    }
    if (base->grid() == Grid::Node)
        s.info.notes.push_back("the node-grid map was resampled to the cell grid (bilinear) for both renderers");
    s.format = base->format();
    const int levels = o.material == PreviewMaterial::Glossy ? chainLevels(s.format, base->size()) : 1;
    buildChain(s.env, *base, levels, o.threads);
    const bool ggx = o.material == PreviewMaterial::Ggx;
    if (ggx && blend) throw Error(Error::Kind::Usage, "preview: the ggx material takes no --blend map");
    if (ggx) {
        std::shared_ptr<const SpecularChain> chain = o.specular;
        if (!chain) {
            SpecularOptions so;
            int n = o.specularSize;
            if (n == 0) {
                const int cube = defaultSize(env.format(), env.size(), Format::Cube);
                n = 8;
                while (n < 128 && n * 2 <= cube) n *= 2;
            }
            so.size = n;
            so.threads = o.threads;
            chain = std::make_shared<const SpecularChain>(prefilterSpecular(env, so));
        }
        buildSpecularChain(s.spec, *chain, o.threads);
        for (const SpecularLevel& l : chain->info) s.info.levelRoughness.push_back(l.roughness);
        if (o.brdf == PreviewBrdf::SplitSum) {
            DfgOptions dopt;
            dopt.size = 64;
            dopt.samples = 512;
            dopt.threads = o.threads;
            s.dfg = dfgTable(dopt);
        }
    }
    if (blend) {
        if (blend->empty()) throw Error(Error::Kind::Usage, "preview: the --blend map is empty");
        s.blend = true;
        if (blend->format() != s.format || blend->size() != base->size()) {
            EnvMap b2 = converted(*blend, s.format, base->size(), o.threads);
            s.info.notes.push_back("--blend: the second map was converted to a " + std::to_string(b2.size()) + " " +
                                   std::string(toString(s.format)) + " map (bilinear)");
            buildChain(s.env2, b2, levels, o.threads);
        } else {
            buildChain(s.env2, *blend, levels, o.threads);
        }
    }
    s.info.format = s.format;
    s.info.envSize = base->size();
    s.info.glossyLevels = ggx ? int(s.spec.levels.size()) : levels;
    s.lod = o.material == PreviewMaterial::Glossy ? lodForRoughness(o.roughness, s.env.texelAngle, levels)
            : ggx                                 ? lodForLevelRoughness(s.info.levelRoughness, o.roughness)
                                                  : 0.0;
    s.info.lod = s.lod;

    // Geometry.
    const bool displaced = o.displacement != nullptr;
    if ((o.object == PreviewObject::Sphere || o.object == PreviewObject::Torus) && !displaced) {
        s.analytic = o.object == PreviewObject::Sphere ? Analytic::Sphere : Analytic::Torus;
        s.info.analytic = true;
        // The GPU's proxy encloses the surface (its facets lie outside it): fragments then
        // intersect the analytic surface along their view ray.
        if (s.analytic == Analytic::Sphere) {
            const int seg = 64, rings = 32;
            const double r = 1.01 / (std::cos(kPi<double> / seg) * std::cos(kPi<double> / (2 * rings)));
            s.gpuMesh = makeSphereMesh(seg, rings, r);
        } else {
            const int seg = 96, sides = 48;
            const double r = (kTorusMinor + 0.02) / (std::cos(kPi<double> / seg) * std::cos(kPi<double> / sides));
            s.gpuMesh = makeTorusMesh(seg, sides, kTorusMajor, r);
        }
    } else {
        Mesh m;
        switch (o.object) {
            case PreviewObject::Sphere: m = makeSphereMesh(256, 128, 1.0); break;
            case PreviewObject::Torus: m = makeTorusMesh(256, 96, kTorusMajor, kTorusMinor); break;
            case PreviewObject::Teapot: m = makeTeapotMesh(14); break;
            case PreviewObject::Mesh: m = loadMeshFile(o.meshPath); break;
        }
        if (o.mask && m.uvs.size() != m.positions.size())
            throw Error(Error::Kind::Usage, "--mask: " + o.meshPath + " has no uv coordinates to read the mask with");
        s.mesh = displaced ? displaceMesh(m, *o.displacement, o.displaceAmount) : m;
        s.gpuMesh = std::move(m);
    }
    s.info.triangles = s.analytic == Analytic::None ? s.mesh.triangles() : s.gpuMesh.triangles();
}

}  // namespace
}  // namespace preview

class PreviewRenderer::Impl {
public:
    preview::Scene scene;
    std::unique_ptr<preview::FrameRenderer> renderer;
};

PreviewRenderer::PreviewRenderer(const EnvMap& env, const PreviewOptions& options, PreviewDevice device,
                                 const EnvMap* blend)
    : impl_(std::make_unique<Impl>()) {
    const auto t0 = std::chrono::steady_clock::now();
    preview::prepare(impl_->scene, env, options, device, blend);
    impl_->renderer = device == PreviewDevice::Gpu ? preview::makeGpuRenderer(impl_->scene)
                                                   : preview::makeCpuRenderer(impl_->scene);
    impl_->scene.info.prepareSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

PreviewRenderer::~PreviewRenderer() = default;

Image PreviewRenderer::render(const PreviewFrame& frame, double* seconds) {
    if (!(frame.blend >= 0.0 && frame.blend <= 1.0) || !std::isfinite(frame.time) || !std::isfinite(frame.yawOffset))
        throw Error(Error::Kind::Usage, "preview: a frame's blend weight must lie in [0, 1] and its time and yaw be finite");
    return impl_->renderer->render(frame, seconds);
}

const PreviewInfo& PreviewRenderer::info() const { return impl_->scene.info; }

Image renderPreview(const EnvMap& env, const PreviewOptions& options, PreviewDevice device, const EnvMap* blend,
                    const PreviewFrame& frame) {
    PreviewRenderer r(env, options, device, blend);
    return r.render(frame);
}

}  // namespace envmap
