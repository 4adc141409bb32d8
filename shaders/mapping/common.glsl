// Shared pieces of the mappings, mirroring libenvmap/include/envmap/mapping/common.h.
// No #version here: the loader (libenvmap/src/gl/shader.cpp) writes it and the defines.

// FORMAT_* and GRID_* (envmap::Format and envmap::Grid values) and the other constants
// shared with the C++: generated from libenvmap/src/shared_constants.h by the loader.
#include "generated/constants.glsl"

const float ENV_PI = 3.14159265358979323846;

// A point on one face of a map (envmap::FaceUV).
struct FaceUV {
    int face;
    float u;
    float v;
};

// Continuous coordinate of texel i's centre on an n-texel axis (gridCentre).
float gridCentre(int grid, int i, int n) {
    if (grid == GRID_CELL) return (float(i) + 0.5) / float(n);
    return n > 1 ? float(i) / float(n - 1) : 0.5;
}

// Continuous coordinate -> texel space with centres at integers (gridToTexel).
float gridToTexel(int grid, float u, int n) {
    if (grid == GRID_CELL) return u * float(n) - 0.5;
    return n > 1 ? u * float(n - 1) : 0.0;
}

bool allFinite(vec3 v) { return !any(isnan(v)) && !any(isinf(v)); }

// safeNormalize: false for zero or non-finite vectors. (GLSL may flush denormals to zero,
// so denormal-only vectors are "zero" here as they are after the C++ rescale's underflow.)
bool safeNormalize(vec3 v, out vec3 n) {
    n = vec3(0.0);
    if (!allFinite(v)) return false;
    float m = max(abs(v.x), max(abs(v.y), abs(v.z)));
    if (!(m > 0.0)) return false;
    v /= m;  // rescale first, as the C++ does
    n = v / sqrt(dot(v, v));
    return true;
}

// std::hypot: scaled so that it neither overflows nor underflows.
float envHypot(float a, float b) {
    float m = max(abs(a), abs(b));
    if (m == 0.0) return 0.0;
    return m * length(vec2(a, b) / m);
}
