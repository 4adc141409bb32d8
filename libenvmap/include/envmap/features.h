// What this build carries, for `envmap --version` and for tests that skip missing back-ends.
#pragma once

#include <string>

namespace envmap {

struct BuildFeatures {
    bool ocio = false;    // OpenColorIO colour transforms
    bool gl = false;      // EGL + OpenGL 4.5 back-end (compiled in; whether a context can be made is a run-time question)
    bool embree = false;  // Embree 3 ray tracing
    std::string version;
    std::string oiioVersion;
};

BuildFeatures buildFeatures();

}  // namespace envmap
