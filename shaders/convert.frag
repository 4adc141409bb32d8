// GPU conversion: one full-screen pass per output face, mirroring envmap::convert
// (libenvmap/src/convert.cpp); the lookup is sampler.glsl (EnvSampler).
//
// Variant defines: FORMAT_IN, GRID_IN, FILTER (see sampler.glsl; FILTER_AREA: the area
// filter over bilinear lookups), FORMAT_OUT, GRID_OUT, OUTSIDE_ZERO (1: output texels
// outside a disk format's domain are zero). The area filter's AREA_OVERSAMPLE, AREA_MAX and
// AREA_RIM_MIN come from libenvmap/src/shared_constants.h (generated/constants.glsl).
#define FILTER_AREA 3
#include "sampler.glsl"
#include "mapping/jacobian.glsl"

uniform ivec2 uOutSize;  // output face width and height
uniform int uFace;       // output face of this pass
uniform bool uRotate;    // false: the identity, skipped as on the CPU (so that -0 stays -0)
uniform mat3 uInverse;   // rotation^T

layout(location = 0) out vec4 outColor;

#if FILTER == FILTER_AREA
// gridTexelBounds (mapping/common.h): the extent of texel i on an n-texel axis.
vec2 gridTexelBounds(int grid, int i, int n) {
    if (grid == GRID_CELL) return vec2(float(i) / float(n), float(i + 1) / float(n));
    if (n <= 1) return vec2(0.0, 1.0);
    float c = float(i) / float(n - 1), h = 0.5 / float(n - 1);
    return vec2(max(c - h, 0.0), min(c + h, 1.0));
}

vec3 areaDirection(float u, float v) {
    vec3 d = envToDirection(FORMAT_OUT, uFace, u, v);
    if (uRotate) d = uInverse * d;
    return d;
}

// areaTexel in convert.cpp, step for step: the same k, the same midpoint sub-samples and
// weights. Sums in float (the CPU's are double).
vec4 areaTexel(int x, int y) {
    vec2 bu = gridTexelBounds(GRID_OUT, x, uOutSize.x), bv = gridTexelBounds(GRID_OUT, y, uOutSize.y);
    float uc = gridCentre(GRID_OUT, x, uOutSize.x), vc = gridCentre(GRID_OUT, y, uOutSize.y);
    float srcDensity = 0.0;
    float pu[5] = float[5](uc, bu.x, bu.y, bu.x, bu.y), pv[5] = float[5](vc, bv.x, bv.x, bv.y, bv.y);
    for (int i = 0; i < 5; ++i) {
        FaceUV sp = envToFace(FORMAT_IN, areaDirection(pu[i], pv[i]));
        srcDensity = max(srcDensity, texelDensity(FORMAT_IN, uSourceSize.x, uSourceSize.y, sp.u, sp.v).x);
    }
    float outDensity = texelDensity(FORMAT_OUT, uOutSize.x, uOutSize.y, uc, vc).y;
    // Clamped before the conversion to int: the ratio is ~1e13 at a lat-long pole or the sphere rim.
    int k = int(clamp(ceil(AREA_OVERSAMPLE * srcDensity / outDensity), 1.0, float(AREA_MAX)));
#if FORMAT_OUT == FORMAT_SPHERE || FORMAT_OUT == FORMAT_PARABOLOID
    bool c0 = envInDomain(FORMAT_OUT, bu.x, bv.x), c1 = envInDomain(FORMAT_OUT, bu.y, bv.x),
         c2 = envInDomain(FORMAT_OUT, bu.x, bv.y), c3 = envInDomain(FORMAT_OUT, bu.y, bv.y);
    if (!(c0 && c1 && c2 && c3) && (c0 || c1 || c2 || c3 || envInDomain(FORMAT_OUT, uc, vc))) k = max(k, AREA_RIM_MIN);
#endif
    vec4 acc = vec4(0.0);
    float total = 0.0;
    for (int j = 0; j < k; ++j) {
        float sv = bv.x + (float(j) + 0.5) / float(k) * (bv.y - bv.x);
        for (int i = 0; i < k; ++i) {
            float su = bu.x + (float(i) + 0.5) / float(k) * (bu.y - bu.x);
            float wt = solidAngleDensity(FORMAT_OUT, su, sv);
            if (wt <= 0.0) continue;
            acc += wt * sampleDirection(areaDirection(su, sv));
            total += wt;
        }
    }
    if (total > 0.0) return acc / total;
    // Wholly outside a disk: the outside policy (Extend: the continuation's value).
#if OUTSIDE_ZERO
    return vec4(0.0);
#else
    return sampleDirection(areaDirection(uc, vc));
#endif
}
#endif

void main() {
    // Framebuffer row y is stored row y: the read-back returns rows bottom-up, i.e. row 0 first.
    int x = int(gl_FragCoord.x), y = int(gl_FragCoord.y);
#if FILTER == FILTER_AREA
    outColor = areaTexel(x, y);
#else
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
#endif
}
