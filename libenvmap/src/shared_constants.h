// Constants that the C++ and the GLSL must agree on, defined once. The list below is the
// only place they are written down:
//   C++   envmap::shared::NAME (constexpr), from this header;
//   GLSL  `#include "generated/constants.glsl"`, a file that is not in shaders/: the shader
//         loader (src/gl/shader.cpp) serves it from sharedConstantsGlsl(), one
//         `#define NAME value` per entry made from this list by the preprocessor, whether the
//         other shaders are the embedded copies or come from $ENVMAP_SHADER_DIR (the constants
//         are compiled into the C++, so the GLSL must come from the same build).
// GpuShader.SharedConstantsReachTheShaders (tests/unit/test_gpu.cpp) pins both sides.
#pragma once

#include <string>

// X(type, NAME, value): value is written as GLSL and C++ both read it.
#define ENVMAP_SHARED_CONSTANTS(X)                                                            \
    /* envmap::Format and envmap::Grid values (shaders/mapping/common.glsl) */               \
    X(int, FORMAT_CUBE, 0)                                                                    \
    X(int, FORMAT_LATLONG, 1)                                                                 \
    X(int, FORMAT_SPHERE, 2)                                                                  \
    X(int, FORMAT_PARABOLOID, 3)                                                              \
    X(int, FORMAT_OCTAHEDRAL_EQUAL_AREA, 4)                                                   \
    X(int, FORMAT_OCTAHEDRAL, 5)                                                              \
    X(int, FORMAT_EAC, 6)                                                                     \
    X(int, GRID_CELL, 0)                                                                      \
    X(int, GRID_NODE, 1)                                                                      \
    /* texels of border on every side of the GPU conversion's source (convert/gl.cpp,      */ \
    /* shaders/sampler.glsl): the bicubic footprint's reach                                */ \
    X(int, SOURCE_PAD, 2)                                                                     \
    /* area filter: sub-samples along each axis of an output texel k = clamp(ceil(          */ \
    /* AREA_OVERSAMPLE * the footprint's length along it in source texels), 1, AREA_MAX)    */ \
    /* (convert/area.cpp, shaders/convert.frag)                                            */ \
    X(double, AREA_OVERSAMPLE, 2.0)                                                           \
    X(int, AREA_MAX, 32)                                                                      \
    /* ... where a lat-long source's v is within AREA_POLE of 0 or 1, the point is the pole */ \
    X(double, AREA_POLE, 1e-6)                                                                \
    /* ... and at least AREA_RIM_MIN where a disk's rim cuts the output texel             */ \
    X(int, AREA_RIM_MIN, 8)                                                                   \
    /* levels of the preview's glossy chain (preview/preview.cpp, shaders/preview/lookup.glsl) */ \
    X(int, PREVIEW_MAX_LEVELS, 10)                                                            \
    /* the preview's analytic torus radii (preview_internal.h, shaders/preview/common.glsl) */ \
    X(double, TORUS_MAJOR, 0.7)                                                               \
    X(double, TORUS_MINOR, 0.3)

namespace envmap::shared {

#define ENVMAP_SHARED_CONSTANT(type, name, value) inline constexpr type name = value;
ENVMAP_SHARED_CONSTANTS(ENVMAP_SHARED_CONSTANT)
#undef ENVMAP_SHARED_CONSTANT

// The GLSL of the list: "#define NAME value\n" per entry, in order.
inline std::string sharedConstantsGlsl() {
    std::string s = "// Generated from libenvmap/src/shared_constants.h: do not edit.\n";
#define ENVMAP_SHARED_CONSTANT(type, name, value) s += "#define " #name " " #value "\n";
    ENVMAP_SHARED_CONSTANTS(ENVMAP_SHARED_CONSTANT)
#undef ENVMAP_SHARED_CONSTANT
    return s;
}

}  // namespace envmap::shared
