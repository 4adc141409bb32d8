// Internal: an Embree 3 device and one triangle mesh into an Embree scene, shared by the
// baker and the preview's mesh tracer (the BVH is built only where those run).
#pragma once

#include "envmap/error.h"
#include "envmap/mapping/common.h"

#include <embree3/rtcore.h>

#include <cstdint>
#include <string>
#include <vector>

namespace envmap::embree {

// rtcNewDevice(config), "" for Embree's defaults. Throws Error(Unsupported) when Embree
// cannot start.
inline RTCDevice newDevice(const std::string& config = "") {
    RTCDevice device = rtcNewDevice(config.empty() ? nullptr : config.c_str());
    if (!device)
        throw Error(Error::Kind::Unsupported, "Embree could not start: error " + std::to_string(int(rtcGetDeviceError(nullptr))));
    return device;
}

// Copies float3 positions and uint32 triangle indices into new Embree buffers, commits the
// geometry and attaches it to `scene` under `id` (or the next free id when id < 0). Returns
// false, with nothing attached, when Embree cannot allocate the buffers.
inline bool attachTriangles(RTCDevice device, RTCScene scene, const std::vector<Vec3f>& positions,
                            const std::vector<std::uint32_t>& indices, long id = -1) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), positions.size()));
    auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), indices.size() / 3));
    if (!v || !ix) {
        rtcReleaseGeometry(g);
        return false;
    }
    for (std::size_t k = 0; k < positions.size(); ++k) {
        v[3 * k] = positions[k].x;
        v[3 * k + 1] = positions[k].y;
        v[3 * k + 2] = positions[k].z;
    }
    for (std::size_t k = 0; k < indices.size(); ++k) ix[k] = indices[k];
    rtcCommitGeometry(g);
    if (id >= 0) rtcAttachGeometryByID(scene, g, unsigned(id));
    else rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    return true;
}

}  // namespace envmap::embree
