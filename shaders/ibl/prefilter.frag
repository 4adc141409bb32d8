// The GGX specular prefilter by filtered importance sampling (J. Křivánek and M. Colbert,
// "Real-time Shading with Filtered Importance Sampling", EGSR 2008), one full-screen pass per
// face of one level: importanceLevel of libenvmap/src/ibl/specular.cpp step for step. The
// sample pattern (tangent-space l, weight n.l, its level before the direction's term) comes
// from the C++ (ibl::lobeSamples) in a storage buffer, so both devices take the same samples.
//
// Variant define LOOKUP: LOOKUP_PADDED (0) reads the solid-angle pyramid from a 2D array
// texture, one layer per face, the levels side by side, each face grown by one texel of
// EnvSampler::fetch (libenvmap/src/gl/padded.h), and filters with texelFetch and float
// weights: EnvSampler's bilinear lookup, seams and corners included. LOOKUP_SEAMLESS_CUBE (1)
// reads the same pyramid as the mip levels of a cube map texture with textureLod and the
// texture unit's seamless filtering (OpenGL 4.5 section 8.13.1), for comparison: the unit's
// corners, its filter weights' fixed-point precision and its level blend differ from
// EnvSampler's (docs/ibl.md, GPU prefiltering).
#include "mapping/common.glsl"
#include "mapping/cube.glsl"

#define LOOKUP_PADDED 0
#define LOOKUP_SEAMLESS_CUBE 1

uniform int uFace;        // output face of this pass
uniform int uSize;        // output face size
uniform int uSourceSize;  // face size of pyramid level 0
uniform float uMaxLod;    // the coarsest pyramid level read (ibl::coarsestLod)
uniform int uSamples;     // entries of the sample buffer

layout(std430, binding = 0) readonly buffer LobeSamples {
    vec4 uPattern[];  // xyz: l in tangent space (z = n), w: lod before the direction's term
};

#if LOOKUP == LOOKUP_PADDED
layout(binding = 0) uniform sampler2DArray uPyramid;

// Level l starts at x = sum_{k < l} (s >> k + 2) = 2 s - 2 (s >> l) + 2 l (s a power of two).
vec3 fetchLevel(int level, int face, int x, int y) {
    int x0 = 2 * uSourceSize - 2 * (uSourceSize >> level) + 2 * level;
    return texelFetch(uPyramid, ivec3(x0 + x + 1, y + 1, face), 0).rgb;
}

// EnvSampler's bilinear lookup on the cell grid (sampler.glsl's footprint and weights).
vec3 bilinearLevel(int level, FaceUV p) {
    int n = uSourceSize >> level;
    float tx = p.u * float(n) - 0.5, ty = p.v * float(n) - 0.5;
    int x0 = clamp(int(floor(tx)), -1, n - 1), y0 = clamp(int(floor(ty)), -1, n - 1);
    int x1 = min(x0 + 1, n), y1 = min(y0 + 1, n);
    float fx = clamp(tx - float(x0), 0.0, 1.0), fy = clamp(ty - float(y0), 0.0, 1.0);
    vec3 a = fetchLevel(level, p.face, x0, y0), b = fetchLevel(level, p.face, x1, y0);
    vec3 c = fetchLevel(level, p.face, x0, y1), d = fetchLevel(level, p.face, x1, y1);
    return (1.0 - fx) * (1.0 - fy) * a + fx * (1.0 - fy) * b + (1.0 - fx) * fy * c + fx * fy * d;
}

// Trilinear: the two levels about lod, blended linearly (the second only when lod is not an
// integer, as on the CPU).
vec3 lookup(vec3 d, float lod) {
    FaceUV p = cubeToFace(d);
    int l0 = int(floor(lod));
    float t = lod - float(l0);
    vec3 v = bilinearLevel(l0, p);
    if (t > 0.0) v = v * (1.0 - t) + bilinearLevel(l0 + 1, p) * t;
    return v;
}
#else
layout(binding = 0) uniform samplerCube uPyramid;

vec3 lookup(vec3 d, float lod) { return textureLod(uPyramid, d, lod).rgb; }
#endif

layout(location = 0) out vec4 outColor;

void main() {
    // Framebuffer row y is the stored row y (convert.frag).
    int x = int(gl_FragCoord.x), y = int(gl_FragCoord.y);
    vec3 n = cubeToDirection(uFace, (float(x) + 0.5) / float(uSize), (float(y) + 0.5) / float(uSize));
    // ibl::frameAbout: t = normalize(Y x n), continuous everywhere but at +-Y.
    vec3 t = vec3(n.z, 0.0, -n.x);
    float len = sqrt(t.x * t.x + t.z * t.z);
    t = len > 1e-12 ? t / len : vec3(1.0, 0.0, 0.0);
    vec3 b = cross(n, t);
    vec3 acc = vec3(0.0);
    float wsum = 0.0;
    for (int i = 0; i < uSamples; ++i) {
        vec4 s = uPattern[i];
        vec3 d = s.x * t + s.y * b + s.z * n;
        float ma = max(abs(d.x), max(abs(d.y), abs(d.z)));
        float lod = clamp(s.w - 1.5 * log2(ma), 0.0, uMaxLod);
        acc += lookup(d, lod) * s.z;  // weight n.l
        wsum += s.z;
    }
    outColor = vec4(wsum > 0.0 ? acc / wsum : vec3(0.0), 1.0);
}
