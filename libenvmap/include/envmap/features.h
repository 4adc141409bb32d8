// What this build carries, for `envmap --version` and for tests that skip missing back-ends.
#pragma once

#include "envmap/export.h"
#include "envmap/modes.h"

#include <cstdint>
#include <string>

namespace envmap {

struct BuildFeatures {
    bool ocio = false;    // OpenColorIO colour transforms
    bool gl = false;      // EGL + OpenGL 4.5 back-end (compiled in; whether a context can be made is a run-time question)
    bool embree = false;  // Embree 3 ray tracing
    std::string version;
    std::string oiioVersion;  // of the OpenImageIO module (loaded to answer), or why it cannot be loaded
};

ENVMAP_API BuildFeatures buildFeatures();

// Where a conversion runs: the CPU, the GPU back-end, or the GPU when a context can be made.
enum class Device : std::uint8_t { Cpu, Gpu, Auto };
inline constexpr ModeName<Device> kDeviceNames[] = {{"cpu", Device::Cpu}, {"gpu", Device::Gpu}, {"auto", Device::Auto}};
constexpr std::span<const ModeName<Device>> modeNames(Device) { return kDeviceNames; }
constexpr std::string_view modeKind(Device) { return "device"; }

}  // namespace envmap
