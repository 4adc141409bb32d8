// GPU conversion: one full-screen pass per output face, mirroring envmap::convert
// (libenvmap/src/convert.cpp); the lookup is sampler.glsl (EnvSampler).
//
// Variant defines: FORMAT_IN, GRID_IN, FILTER (see sampler.glsl), FORMAT_OUT, GRID_OUT,
// OUTSIDE_ZERO (1: output texels outside a disk format's domain are zero).
#include "sampler.glsl"

uniform ivec2 uOutSize;  // output face width and height
uniform int uFace;       // output face of this pass
uniform bool uRotate;    // false: the identity, skipped as on the CPU (so that -0 stays -0)
uniform mat3 uInverse;   // rotation^T

layout(location = 0) out vec4 outColor;

void main() {
    // Framebuffer row y is stored row y: the read-back returns rows bottom-up, i.e. row 0 first.
    int x = int(gl_FragCoord.x), y = int(gl_FragCoord.y);
    float u = gridCentre(GRID_OUT, x, uOutSize.x), v = gridCentre(GRID_OUT, y, uOutSize.y);
#if OUTSIDE_ZERO
    if (!envInDomain(FORMAT_OUT, u, v)) {
        outColor = vec4(0.0);
        return;
    }
#endif
    vec3 d = envToDirection(FORMAT_OUT, uFace, u, v);
    if (uRotate) d = uInverse * d;
    outColor = sampleDirection(d);
}
