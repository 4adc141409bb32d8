// GPU conversion: one full-screen pass per output face, mirroring envmap::convert
// (libenvmap/src/convert.cpp); the lookup is sampler.glsl (EnvSampler).
//
// Variant defines: FORMAT_IN, GRID_IN, FILTER (see sampler.glsl; FILTER_AREA: the area
// filter over bilinear lookups), FORMAT_OUT, GRID_OUT, OUTSIDE_ZERO (1: output texels
// outside a disk format's domain are zero). The area filter's AREA_OVERSAMPLE, AREA_MAX,
// AREA_POLE and AREA_RIM_MIN come from libenvmap/src/shared_constants.h (generated/constants.glsl).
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

// countFor in convert/area.cpp: ceil(ratio) within [1, AREA_MAX], clamped before the
// conversion to int (the ratio is ~1e13 at a lat-long pole or the sphere rim; NaN: the cap).
int areaCount(float ratio) { return ratio < float(AREA_MAX) ? max(1, int(ceil(ratio))) : AREA_MAX; }

#define AREA_SEVERAL_FACES (FORMAT_IN == FORMAT_CUBE || FORMAT_IN == FORMAT_EAC || FORMAT_IN == FORMAT_PARABOLOID)

// SourcePoint in convert/area.cpp: a footprint point's direction, its place in the source and
// (sources of several faces) the source's densest texels per radian there.
struct SourcePoint {
    vec3 d;
    FaceUV p;
    float density;
};

// sourceChord in convert/area.cpp: the chord between two source points in source texels
// (one-face sources: texel coordinates, a lat-long's columns wrapped and a pole taking the
// other point's column, an octahedral map's images across its edges and corners; several
// faces: the unit directions' chord times the denser end's density).
float sourceChord(SourcePoint a, SourcePoint b) {
#if AREA_SEVERAL_FACES
    return length(a.d - b.d) * max(a.density, b.density);
#else
    vec2 s = GRID_IN == GRID_CELL ? vec2(uSourceSize) : max(vec2(uSourceSize - 1), vec2(1.0));
    float du = b.p.u - a.p.u, dv = b.p.v - a.p.v;
#if FORMAT_IN == FORMAT_LATLONG
    if (min(a.p.v, b.p.v) <= AREA_POLE || max(a.p.v, b.p.v) >= 1.0 - AREA_POLE) du = 0.0;
    du -= floor(du + 0.5);
#endif
    float len = length(vec2(du, dv) * s);
#if FORMAT_IN == FORMAT_OCTAHEDRAL || FORMAT_IN == FORMAT_OCTAHEDRAL_EQUAL_AREA
    float u = b.p.u, v = b.p.v;
    vec2 image[8] = vec2[8](vec2(-u, 1.0 - v), vec2(2.0 - u, 1.0 - v), vec2(1.0 - u, -v), vec2(1.0 - u, 2.0 - v),
                            vec2(u - 1.0, v - 1.0), vec2(u + 1.0, v - 1.0), vec2(u - 1.0, v + 1.0), vec2(u + 1.0, v + 1.0));
    for (int i = 0; i < 8; ++i) len = min(len, length((image[i] - vec2(a.p.u, a.p.v)) * s));
#endif
    return len;
#endif
}

// areaTexel in convert/area.cpp, step for step: the same counts (RowCounts), the same
// midpoint sub-samples and weights. Sums in float (the CPU's are double).
vec4 areaTexel(int x, int y) {
    vec2 bu = gridTexelBounds(GRID_OUT, x, uOutSize.x), bv = gridTexelBounds(GRID_OUT, y, uOutSize.y);
    float uc = gridCentre(GRID_OUT, x, uOutSize.x), vc = gridCentre(GRID_OUT, y, uOutSize.y);
    float pu[3] = float[3](bu.x, uc, bu.y), pv[3] = float[3](bv.x, vc, bv.y);
    SourcePoint p[9];  // [v * 3 + u]
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
            vec3 d = areaDirection(pu[i], pv[j]);
            FaceUV q = envToFace(FORMAT_IN, d);
            float density = 0.0;
#if AREA_SEVERAL_FACES
            d = normalize(d);
            density = texelDensity(FORMAT_IN, uSourceSize.x, uSourceSize.y, q.u, q.v).x;
#endif
            p[j * 3 + i] = SourcePoint(d, q, density);
        }
    float lu = 0.0, lv = 0.0;
    for (int r = 0; r < 3; ++r) {
        lu = max(lu, sourceChord(p[r * 3], p[r * 3 + 1]) + sourceChord(p[r * 3 + 1], p[r * 3 + 2]));
        lv = max(lv, sourceChord(p[r], p[3 + r]) + sourceChord(p[3 + r], p[6 + r]));
    }
    ivec2 k = ivec2(areaCount(AREA_OVERSAMPLE * lu), areaCount(AREA_OVERSAMPLE * lv));
#if FORMAT_OUT == FORMAT_SPHERE || FORMAT_OUT == FORMAT_PARABOLOID
    bool c0 = envInDomain(FORMAT_OUT, bu.x, bv.x), c1 = envInDomain(FORMAT_OUT, bu.y, bv.x),
         c2 = envInDomain(FORMAT_OUT, bu.x, bv.y), c3 = envInDomain(FORMAT_OUT, bu.y, bv.y);
    if (!(c0 && c1 && c2 && c3) && (c0 || c1 || c2 || c3 || envInDomain(FORMAT_OUT, uc, vc))) k = max(k, ivec2(AREA_RIM_MIN));
#endif
    vec4 acc = vec4(0.0);
    float total = 0.0;
    for (int j = 0; j < k.y; ++j) {
        float sv = bv.x + (float(j) + 0.5) / float(k.y) * (bv.y - bv.x);
        for (int i = 0; i < k.x; ++i) {
            float su = bu.x + (float(i) + 0.5) / float(k.x) * (bu.y - bu.x);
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
