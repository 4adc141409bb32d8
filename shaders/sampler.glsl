// Point lookups of the source map by direction, mirroring envmap::EnvSampler
// (libenvmap/src/sampler.cpp) branch for branch.
//
// Variant defines: FORMAT_IN (FORMAT_*), GRID_IN (GRID_*), FILTER (0 nearest, 1 bilinear,
// 2 bicubic). The source is a 2D array texture, one layer per face, each face padded by
// SOURCE_PAD texels on every side holding exactly what EnvSampler::fetch returns there (the
// neighbouring cube face, corners the mean of three, the lat-long wrap and half turn over
// the poles, the disk formats' guard texels), and inside the face the guard values outside
// the disk. Filtering is done here with texelFetch and float weights, not by the texture
// unit, whose filter weights carry only a few fractional bits (8 on current NVIDIA GPUs).
#include "blends.glsl"

layout(binding = 0) uniform sampler2DArray uSource;
uniform ivec2 uSourceSize;  // face width and height, without the padding
uniform vec4 uRimMean;      // sphere map: the value at the rim direction -Z (EnvSampler's rim mean)

vec4 fetchTexel(int face, int x, int y) { return texelFetch(uSource, ivec3(x + SOURCE_PAD, y + SOURCE_PAD, face), 0); }

// nearestIndex in sampler.cpp; lround = round half away from zero.
int nearestIndex(float u, int n) {
#if GRID_IN == GRID_CELL
    return clamp(int(floor(u * float(n))), 0, n - 1);
#else
    if (n <= 1) return 0;
    float t = u * float(n - 1);
    float f = floor(t);
    return clamp(int(f) + ((t - f >= 0.5) ? 1 : 0), 0, n - 1);
#endif
}

struct Footprint {
    int x0, y0, x1, y1;
    float fx, fy;
};

Footprint footprint(float u, float v, int w, int h) {
    float tx = gridToTexel(GRID_IN, u, w), ty = gridToTexel(GRID_IN, v, h);
    int x0 = int(floor(tx)), y0 = int(floor(ty));
#if GRID_IN == GRID_NODE
    x0 = clamp(x0, 0, max(0, w - 2));
    y0 = clamp(y0, 0, max(0, h - 2));
    int x1 = min(x0 + 1, w - 1), y1 = min(y0 + 1, h - 1);
#else
    x0 = clamp(x0, -1, w - 1);
    y0 = clamp(y0, -1, h - 1);
    int x1 = min(x0 + 1, w), y1 = min(y0 + 1, h);
#endif
    return Footprint(x0, y0, x1, y1, clamp(tx - float(x0), 0.0, 1.0), clamp(ty - float(y0), 0.0, 1.0));
}

vec4 bilinear(int face, float u, float v) {
    Footprint fp = footprint(u, v, uSourceSize.x, uSourceSize.y);
    vec4 a = fetchTexel(face, fp.x0, fp.y0);
    vec4 b = fetchTexel(face, fp.x1, fp.y0);
    vec4 c = fetchTexel(face, fp.x0, fp.y1);
    vec4 d = fetchTexel(face, fp.x1, fp.y1);
    float fx = fp.fx, fy = fp.fy;
    float w00 = (1.0 - fx) * (1.0 - fy), w10 = fx * (1.0 - fy), w01 = (1.0 - fx) * fy, w11 = fx * fy;
    return w00 * a + w10 * b + w01 * c + w11 * d;
}

void catmullRom(float t, out float w[4]) {
    float t2 = t * t, t3 = t2 * t;
    w[0] = 0.5 * (-t3 + 2.0 * t2 - t);
    w[1] = 0.5 * (3.0 * t3 - 5.0 * t2 + 2.0);
    w[2] = 0.5 * (-3.0 * t3 + 4.0 * t2 + t);
    w[3] = 0.5 * (t3 - t2);
}

// Catmull-Rom over 4x4 texels, clamped to the range of the central 2x2.
vec4 bicubic(int face, float u, float v) {
    int w = uSourceSize.x, h = uSourceSize.y;
    Footprint fp = footprint(u, v, w, h);
    float wx[4], wy[4];
    catmullRom(fp.fx, wx);
    catmullRom(fp.fy, wy);
    vec4 sum = vec4(0.0), lo = vec4(1.0 / 0.0), hi = vec4(-1.0 / 0.0);
    for (int j = 0; j < 4; ++j) {
        int y = fp.y0 - 1 + j;
#if GRID_IN == GRID_NODE
        y = clamp(y, 0, h - 1);
#endif
        for (int i = 0; i < 4; ++i) {
            int x = fp.x0 - 1 + i;
#if GRID_IN == GRID_NODE
            x = clamp(x, 0, w - 1);
#endif
            vec4 t = fetchTexel(face, x, y);
            sum += (wx[i] * wy[j]) * t;
            if ((i == 1 || i == 2) && (j == 1 || j == 2)) {
                lo = min(lo, t);
                hi = max(hi, t);
            }
        }
    }
    // std::clamp on the CPU passes a NaN sum through; GLSL's clamp may not: keep NaN explicitly.
    return mix(clamp(sum, lo, hi), sum, isnan(sum));
}

vec4 interpolate(int face, float u, float v) {
#if FILTER == 2
    return bicubic(face, u, v);
#else
    return bilinear(face, u, v);
#endif
}

vec4 sampleFace(int face, float u, float v) {
#if FILTER == 0
    return fetchTexel(face, nearestIndex(u, uSourceSize.x), nearestIndex(v, uSourceSize.y));
#else
    vec4 o = interpolate(face, u, v);
#if FORMAT_IN == FORMAT_SPHERE
    o = sphereRimBlend(o, uRimMean, u, v, uSourceSize.x);
#endif
    return o;
#endif
}

vec4 sampleDirection(vec3 d) {
#if FORMAT_IN == FORMAT_PARABOLOID && FILTER != 0
    vec3 n;
    float t;
    if (paraboloidSeam(d, uSourceSize.x, n, t)) {
        vec2 f = paraboloidHalfUV(PARABOLOID_FRONT, n), b = paraboloidHalfUV(PARABOLOID_BACK, n);
        return paraboloidSeamBlend(interpolate(PARABOLOID_FRONT, f.x, f.y), interpolate(PARABOLOID_BACK, b.x, b.y), t);
    }
#endif
    FaceUV p = envToFace(FORMAT_IN, d);
    return sampleFace(p.face, p.u, p.v);
}
