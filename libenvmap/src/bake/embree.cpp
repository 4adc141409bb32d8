// The Embree 3 baker: n x n rays per cube texel from the probe, the shared shading model at
// the nearest hit, the background (bilinear EnvSampler) where a ray misses.
//
// Rows of the six faces are split over parallelFor workers; every texel depends only on its
// own rays, so the output is identical for any thread count. The BVH is built here, only
// when this baker runs. Ray i of a texel starts on the near plane of its face (t_near =
// near * |cube point|, the distance along the ray to the plane at `near` along the face
// axis), which is where the raster baker's near plane cuts it too.
#include "bake/bakers.h"
#include "bake/shading.h"
#include "embree/triangles.h"

#include "envmap/error.h"
#include "envmap/parallel.h"

#include <embree3/rtcore.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>

namespace envmap::baking {

namespace {

struct DeviceErrors {
    std::mutex mutex;
    std::string first;
};

void onDeviceError(void* user, RTCError code, const char* message) {
    auto* e = static_cast<DeviceErrors*>(user);
    std::lock_guard<std::mutex> lock(e->mutex);
    if (e->first.empty()) e->first = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

class Embree {
public:
    explicit Embree(int threads) {
        const std::string config = threads > 0 ? "threads=" + std::to_string(threads) : "";
        device_ = embree::newDevice(config);
        rtcSetDeviceErrorFunction(device_, onDeviceError, &errors_);
    }
    ~Embree() {
        if (scene_) rtcReleaseScene(scene_);
        rtcReleaseDevice(device_);
    }
    Embree(const Embree&) = delete;
    Embree& operator=(const Embree&) = delete;

    void build(const Scene& s) {
        scene_ = rtcNewScene(device_);
        rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);  // watertight along shared edges
        rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
        for (std::size_t i = 0; i < s.meshes.size(); ++i) {
            const SceneMesh& m = s.meshes[i];
            if (!embree::attachTriangles(device_, scene_, m.positions, m.indices, long(i)))
                throw Error(Error::Kind::Internal, "Embree could not allocate the geometry of mesh " + std::to_string(i));
        }
        rtcCommitScene(scene_);
        check("building the BVH");
    }

    void check(const char* what) {
        std::lock_guard<std::mutex> lock(errors_.mutex);
        if (!errors_.first.empty()) throw Error(Error::Kind::Internal, std::string("Embree failed ") + what + ": " + errors_.first);
    }

    RTCScene scene() const { return scene_; }

private:
    RTCDevice device_ = nullptr;
    RTCScene scene_ = nullptr;
    DeviceErrors errors_;
};

// splitmix64 (Steele, Lea, Flood 2014): a stateless hash for deterministic jitter.
std::uint64_t mix(std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}
double unit(std::uint64_t h) { return double(h >> 11) * 0x1.0p-53; }

struct WorkerCounts {
    std::int64_t primary = 0, shadow = 0, backface = 0, miss = 0;
    char pad[32];
};


// Jitter of sample s within its stratum of texel x in row r: (0.5, 0.5) without --jitter.
Vec2d jitterAt(const BakeOptions& o, std::int64_t r, int x, int s) {
    if (!o.jitter) return {0.5, 0.5};
    const std::uint64_t h = mix(mix(mix(o.seed) ^ std::uint64_t(r)) ^ (std::uint64_t(x) << 24 | std::uint64_t(s)));
    return {unit(h), unit(mix(h))};
}

RTCRayHit primaryRay(const Vec3f& origin, const Vec3d& dir, float tnear) {
    RTCRayHit rh;
    rh.ray.org_x = origin.x;
    rh.ray.org_y = origin.y;
    rh.ray.org_z = origin.z;
    rh.ray.dir_x = float(dir.x);
    rh.ray.dir_y = float(dir.y);
    rh.ray.dir_z = float(dir.z);
    rh.ray.tnear = tnear;
    rh.ray.tfar = std::numeric_limits<float>::infinity();
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    return rh;
}

// The shadow ray from p towards the light, stopping short of a light at a finite distance.
RTCRay shadowRay(const Vec3f& p, const LightEval& e, float shadowEps) {
    RTCRay sr;
    sr.org_x = p.x;
    sr.org_y = p.y;
    sr.org_z = p.z;
    sr.dir_x = e.toLight.x;
    sr.dir_y = e.toLight.y;
    sr.dir_z = e.toLight.z;
    sr.tnear = 0.0f;
    sr.tfar = std::isfinite(e.distance) ? e.distance * (1.0f - 1e-5f) - shadowEps : std::numeric_limits<float>::infinity();
    sr.time = 0.0f;
    sr.mask = 0xFFFFFFFFu;
    sr.id = 0;
    sr.flags = 0;
    return sr;
}

// Offset of shadow-ray origins off the surface, relative to the scene's and the probe's scale.
float shadowOffset(const Scene& scene, const Vec3f& origin) {
    const float scale = std::max(1.0f, std::max(std::abs(origin.x), std::max(std::abs(origin.y), std::abs(origin.z))));
    const Vec3d bmin = scene.boundsMin(), bmax = scene.boundsMax();
    const float extent = bmin.x <= bmax.x ? float(glm::length(bmax - bmin)) : 1.0f;
    return 1e-5f * std::max(scale, extent);
}

// What every ray of one bake shares.
struct Tracer {
    const BakeJob& job;
    RTCScene rtScene;
    const Background& background;
    Vec3f origin;
    float shadowEps;

    // Sum of the lights' terms at sp, each unless its shadow ray is blocked (--shadows).
    Vec3f lightSum(const SurfacePoint& sp, WorkerCounts& c) const {
        Vec3f sum(0.0f);
        for (const SceneLight& l : job.scene.lights) {
            const LightEval e = evalLight(l, sp.position);
            const Vec3f term = lightTerm(e, sp.normal);
            if (!(term.x > 0.0f || term.y > 0.0f || term.z > 0.0f)) continue;
            if (job.options.shadows) {
                // The shadow ray leaves from just above the surface, on the side seen.
                RTCRay sr = shadowRay(sp.position + sp.geometric * shadowEps, e, shadowEps);
                RTCIntersectContext ctx;
                rtcInitIntersectContext(&ctx);
                if (sr.tfar > 0.0f) rtcOccluded1(rtScene, &ctx, &sr);
                ++c.shadow;
                if (sr.tfar < 0.0f && sr.tfar == -std::numeric_limits<float>::infinity()) continue;
            }
            sum += term;
        }
        return sum;
    }

    // Radiance along the ray from the probe through cube point cp: the shaded nearest hit, or
    // the background where it misses.
    Vec3d radiance(const Vec3d& cp, WorkerCounts& c) const {
        const double len = glm::length(cp);
        const Vec3d dir = cp / len;
        RTCRayHit rh = primaryRay(origin, dir, float(job.options.nearPlane * len));
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        rtcIntersect1(rtScene, &ctx, &rh);
        ++c.primary;
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
            ++c.miss;
            return Vec3d(background(dir));
        }
        SurfacePoint sp = evalSurface(job.scene, int(rh.hit.geomID), int(rh.hit.primID), rh.hit.u, rh.hit.v);
        if (faceTowards(sp, Vec3f(dir))) ++c.backface;
        return Vec3d(shade(sp.baseColor, sp.emissive, lightSum(sp, c), job.ambient));
    }

    // Row r of the six faces' rows (face r / size, row r % size): each texel the mean of its
    // n x n stratified samples.
    void row(std::int64_t r, ImageView fv, WorkerCounts& c) const {
        const BakeOptions& o = job.options;
        const int size = o.size, n = job.samplesPerAxis;
        const int face = int(r / size), y = int(r % size);
        for (int x = 0; x < size; ++x) {
            Vec3d sum(0.0);
            for (int sy = 0; sy < n; ++sy)
                for (int sx = 0; sx < n; ++sx) {
                    const Vec2d j = jitterAt(o, r, x, sy * n + sx);
                    const double u = sampleCoord(o.grid, x, size, sx, n, j.x);
                    const double v = sampleCoord(o.grid, y, size, sy, n, j.y);
                    sum += radiance(cube::toCubePoint(face, u, v), c);
                }
            float* px = fv.at(x, y);
            const double inv = 1.0 / double(n * n);
            px[0] = float(sum.x * inv);
            px[1] = float(sum.y * inv);
            px[2] = float(sum.z * inv);
        }
    }
};

// Progress over finished rows for the caller's callback, which is called by one worker at a
// time: a worker that finds it busy skips this report.
class RowProgress {
public:
    RowProgress(const std::function<bool(double)>& callback, std::int64_t rows) : callback_(callback), rows_(rows) {}
    void rowDone() {
        const std::int64_t done = rowsDone_.fetch_add(1) + 1;
        if (callback_ && mutex_.try_lock()) {
            if (done > lastReported_) {
                lastReported_ = done;
                if (!callback_(double(done) / double(rows_))) cancelled_ = true;
            }
            mutex_.unlock();
        }
    }
    bool cancelled() const { return cancelled_.load(); }

private:
    const std::function<bool(double)>& callback_;
    const std::int64_t rows_;
    std::atomic<std::int64_t> rowsDone_{0};
    std::atomic<bool> cancelled_{false};
    std::mutex mutex_;
    std::int64_t lastReported_ = 0;  // guarded by mutex_
};

void fillReport(BakeReport& rep, const std::vector<WorkerCounts>& counts, double setupSeconds, double renderSeconds,
                int threads) {
    for (const auto& c : counts) {
        rep.primaryRays += c.primary;
        rep.shadowRays += c.shadow;
        rep.backfaceSamples += c.backface;
        rep.missSamples += c.miss;
    }
    rep.setupSeconds = setupSeconds;
    rep.renderSeconds = renderSeconds;
    rep.mraysPerSecond = rep.renderSeconds > 0 ? double(rep.primaryRays + rep.shadowRays) / rep.renderSeconds * 1e-6 : 0.0;
    rep.device = "cpu (Embree " RTC_VERSION_STRING ", " + std::to_string(threads) + " threads)";
}

}  // namespace

bool embreeAvailable(std::string* why) {
    RTCDevice d = rtcNewDevice("threads=1");
    if (!d) {
        if (why) *why = "Embree could not create a device";
        return false;
    }
    rtcReleaseDevice(d);
    return true;
}

namespace {

// The BVH and the background's sampler, built once; each bake traces one probe.
class EmbreeScene final : public PreparedScene {
public:
    EmbreeScene(const Scene& scene, const BakeOptions& o)
        : rt_(o.threads > 0 ? resolveThreads(o.threads) : 0), background_(scene) {
        rt_.build(scene);
    }

    EnvMap bake(const BakeJob& job) override {
        const BakeOptions& o = job.options;
        using clock = std::chrono::steady_clock;
        const auto t1 = clock::now();
        const int threads = resolveThreads(o.threads);
        EnvMap out(Format::Cube, o.size, 3, o.grid);
        std::vector<WorkerCounts> counts(std::size_t(threads) + 1);
        const std::int64_t rows = std::int64_t(o.size) * 6;
        RowProgress progress(o.progress, rows);
        const Vec3f origin(o.position);
        const Tracer tracer{job, rt_.scene(), background_, origin, shadowOffset(job.scene, origin)};
        parallelFor(rows, o.threads, [&](std::int64_t begin, std::int64_t end, int worker) {
            for (std::int64_t r = begin; r < end; ++r) {
                tracer.row(r, out.face(int(r / o.size)), counts[std::size_t(worker)]);
                progress.rowDone();
            }
        }, 1, [&] { return progress.cancelled(); });
        rt_.check("tracing");
        if (progress.cancelled()) throw Error(Error::Kind::Output, "bake cancelled");
        if (o.progress) o.progress(1.0);
        const auto t2 = clock::now();
        fillReport(job.report, counts, 0.0, std::chrono::duration<double>(t2 - t1).count(), threads);
        return out;
    }

private:
    Embree rt_;
    const Background background_;
};

}  // namespace

std::unique_ptr<PreparedScene> prepareEmbree(const Scene& scene, const BakeOptions& o) {
    const auto t0 = std::chrono::steady_clock::now();
    auto prepared = std::make_unique<EmbreeScene>(scene, o);
    prepared->setupSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return prepared;
}

EnvMap bakeEmbree(const BakeJob& job) {
    const auto prepared = prepareEmbree(job.scene, job.options);
    EnvMap out = prepared->bake(job);
    job.report.setupSeconds = prepared->setupSeconds;
    return out;
}

}  // namespace envmap::baking
