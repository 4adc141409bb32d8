// The CPU preview's mesh queries through Embree 3 (built only with ENVMAP_HAS_EMBREE).
#include "embree/triangles.h"
#include "preview/preview_internal.h"

#include "envmap/error.h"

#include <embree3/rtcore.h>

#include <limits>
#include <string>

namespace envmap::preview {

namespace {

class EmbreeTracer final : public MeshTracer {
public:
    explicit EmbreeTracer(const Mesh& m) {
        device_ = embree::newDevice();
        scene_ = rtcNewScene(device_);
        rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
        rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
        if (!embree::attachTriangles(device_, scene_, m.positions, m.indices)) {
            release();
            throw Error(Error::Kind::Unsupported, "Embree could not allocate the preview mesh");
        }
        rtcCommitScene(scene_);
        if (rtcGetDeviceError(device_) != RTC_ERROR_NONE) {
            release();
            throw Error(Error::Kind::Internal, "Embree failed to build the preview mesh's BVH");
        }
    }
    ~EmbreeTracer() override { release(); }

    bool intersect(const Vec3d& o, const Vec3d& d, double tnear, MeshHit& hit) const override {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRayHit rh{};
        rh.ray.org_x = float(o.x);
        rh.ray.org_y = float(o.y);
        rh.ray.org_z = float(o.z);
        rh.ray.dir_x = float(d.x);
        rh.ray.dir_y = float(d.y);
        rh.ray.dir_z = float(d.z);
        rh.ray.tnear = float(tnear);
        rh.ray.tfar = std::numeric_limits<float>::infinity();
        rh.ray.mask = 0xFFFFFFFFu;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene_, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
        hit.t = rh.ray.tfar;
        hit.triangle = rh.hit.primID;
        hit.b1 = rh.hit.u;
        hit.b2 = rh.hit.v;
        return true;
    }

private:
    void release() {
        if (scene_) rtcReleaseScene(scene_);
        if (device_) rtcReleaseDevice(device_);
        scene_ = nullptr;
        device_ = nullptr;
    }
    RTCDevice device_ = nullptr;
    RTCScene scene_ = nullptr;
};

}  // namespace

std::unique_ptr<MeshTracer> makeMeshTracer(const Mesh& mesh) { return std::make_unique<EmbreeTracer>(mesh); }
bool meshTracerAvailable() { return true; }

}  // namespace envmap::preview
