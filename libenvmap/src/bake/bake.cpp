// bake(): option checks, the ambient term, dispatch to a baker; stubs for bakers this build
// does not carry.
#include "bake/bakers.h"
#include "bake/shading.h"

#include "envmap/convert.h"
#include "envmap/error.h"
#include "envmap/sampler.h"

#include <cmath>
#include <memory>
#include <sstream>

namespace envmap {

namespace baking {

Background::Background(const Scene& scene) {
    if (scene.background && !scene.background->empty())
        sampler_ = std::make_unique<EnvSampler>(*scene.background, Filter::Bilinear);
}

Vec3f Background::operator()(const Vec3d& d) const {
    if (!sampler_) return Vec3f(0.0f);
    float v[4] = {0, 0, 0, 0};
    sampler_->sample(d, v);
    if (sampler_->map().channels() < 3) return Vec3f(v[0]);
    return Vec3f(v[0], v[1], v[2]);
}

Vec3f backgroundMean(const EnvMap& src) {
    // Cube maps are summed with exact texel solid angles; other formats are first resampled
    // (bilinear) to a cube of at least their angular resolution, then summed the same way.
    EnvMap resampled;
    const EnvMap* m = &src;
    if (src.format() != Format::Cube) {
        ConvertOptions co;
        co.to = Format::Cube;
        co.size = std::max(32, 2 * defaultSize(src.format(), src.size(), Format::Cube));
        co.filter = Filter::Bilinear;
        resampled = convert(src, co);
        m = &resampled;
    }
    const int n = m->faceWidth(), c = m->channels();
    double sum[3] = {0, 0, 0}, total = 0.0;
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const double w = cubeTexelSolidAngle(m->grid(), x, y, n);
                const float* p = m->face(f).at(x, y);
                for (int k = 0; k < 3; ++k) {
                    const float v = p[c < 3 ? 0 : k];
                    if (std::isfinite(v)) sum[k] += w * double(v);
                }
                total += w;
            }
    return Vec3f(float(sum[0] / total), float(sum[1] / total), float(sum[2] / total));
}

#if !ENVMAP_HAS_EMBREE
EnvMap bakeEmbree(const BakeJob&) {
    throw Error(Error::Kind::Unsupported, "--method embree: this build has no Embree 3 (configure with libembree-dev installed)");
}
std::unique_ptr<PreparedScene> prepareEmbree(const Scene&, const BakeOptions&) {
    throw Error(Error::Kind::Unsupported, "--method embree: this build has no Embree 3 (configure with libembree-dev installed)");
}
bool embreeAvailable(std::string* why) {
    if (why) *why = "this build has no Embree 3";
    return false;
}
#endif

#if !ENVMAP_HAS_GL
EnvMap bakeRaster(const BakeJob&) {
    throw Error(Error::Kind::Unsupported, "--method raster: this build has no EGL/OpenGL back-end");
}
bool rasterAvailable(std::string* why) {
    if (why) *why = "this build has no EGL/OpenGL back-end";
    return false;
}
#endif

}  // namespace baking

bool bakeAvailable(BakeMethod m, std::string* why) {
    return m == BakeMethod::Embree ? baking::embreeAvailable(why) : baking::rasterAvailable(why);
}

namespace {

// The checks of bake()'s options but the probe position; returns n, with spp = n x n.
int checkOptions(const Scene& scene, const BakeOptions& o) {
    if (o.size <= 0 || o.size > 16384) throw Error(Error::Kind::Usage, "bake: --size must be in 1..16384");
    if (o.grid == Grid::Node && o.size < 2) throw Error(Error::Kind::Usage, "bake: a node-grid cube needs --size >= 2");
    const int n = int(std::lround(std::sqrt(double(std::max(o.spp, 0)))));
    if (o.spp < 1 || n * n != o.spp || n > 64)
        throw Error(Error::Kind::Usage, "bake: --spp must be a square number 1, 4, 9, ..., 4096 (samples sit on an n x n "
                                        "grid of strata), got " + std::to_string(o.spp));
    if (!(o.nearPlane > 0.0) || !std::isfinite(o.nearPlane))
        throw Error(Error::Kind::Usage, "bake: the near plane must be a positive distance");
    checkSceneExtent(scene, scene.path.empty() ? std::string("scene") : scene.path);
    if (o.threads < 0) throw Error(Error::Kind::Usage, "bake: --threads must be 0 (all cores) or positive");
    if (o.method == BakeMethod::Raster && (o.shadows || o.jitter))
        throw Error(Error::Kind::Usage, std::string("bake: ") + (o.shadows ? "--shadows" : "jitter") +
                                            " is an option of the Embree baker only");
    return n;
}

void checkPosition(const Vec3d& p) {
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
        throw Error(Error::Kind::Usage, "bake: the probe position must be finite");
    for (int i = 0; i < 3; ++i)
        if (std::abs(p[i]) > kMaxSceneCoordinate) {
            std::ostringstream os;
            os << p[i];
            throw Error(Error::Kind::Usage, "bake: the probe position has the coordinate " + os.str() +
                                                "; coordinates must lie within +-1e18 (what single-precision rays can "
                                                "start from)");
        }
}

void startReport(BakeReport& report, const Scene& scene, const BakeOptions& o) {
    report = BakeReport{};
    report.method = std::string(toString(o.method));
    report.spp = o.spp;
    report.ambient = scene.background ? baking::backgroundMean(*scene.background) : Vec3f(0.0f);
}

void finishReport(BakeReport& report, const BakeOptions& o) {
    report.samples = std::int64_t(o.size) * o.size * 6 * o.spp;
    if (report.samples > 0 && report.backfaceSamples * 2 > report.samples)
        report.warnings.push_back("bake: " + std::to_string(int(100.0 * double(report.backfaceSamples) / double(report.samples))) +
                                  "% of samples see the back of a surface; the probe is probably inside geometry");
}

}  // namespace

EnvMap bake(const Scene& scene, const BakeOptions& o, BakeReport* reportOut) {
    BakeReport local;
    BakeReport& report = reportOut ? *reportOut : local;
    const int n = checkOptions(scene, o);
    checkPosition(o.position);
    startReport(report, scene, o);
    const baking::BakeJob job{scene, o, n, report.ambient, report};
    EnvMap out = o.method == BakeMethod::Embree ? baking::bakeEmbree(job) : baking::bakeRaster(job);
    finishReport(report, o);
    return out;
}

struct ProbeBaker::Impl {
    const Scene& scene;
    BakeOptions options;
    int samplesPerAxis = 1;
    std::unique_ptr<baking::PreparedScene> prepared;  // Embree; null for raster
};

ProbeBaker::ProbeBaker(const Scene& scene, const BakeOptions& options)
    : impl_(std::make_unique<Impl>(Impl{scene, options, checkOptions(scene, options), nullptr})) {
    if (options.method == BakeMethod::Embree) impl_->prepared = baking::prepareEmbree(scene, options);
}

ProbeBaker::~ProbeBaker() = default;

double ProbeBaker::setupSeconds() const { return impl_->prepared ? impl_->prepared->setupSeconds : 0.0; }

EnvMap ProbeBaker::bake(const Vec3d& position, BakeReport* reportOut) {
    BakeReport local;
    BakeReport& report = reportOut ? *reportOut : local;
    checkPosition(position);
    BakeOptions o = impl_->options;
    o.position = position;
    startReport(report, impl_->scene, o);
    const baking::BakeJob job{impl_->scene, o, impl_->samplesPerAxis, report.ambient, report};
    EnvMap out = impl_->prepared ? impl_->prepared->bake(job) : baking::bakeRaster(job);
    finishReport(report, o);
    return out;
}

}  // namespace envmap
