// Local measures of each mapping, mirroring libenvmap/src/jacobian.h line for line (the
// derivations are there): the solid-angle density dOmega/(du dv) and the texels per radian
// along a face's densest (x) and sparsest (y) directions. One deviation for float: the
// lat-long cos(lat) = cos(pi (0.5 - v)) is computed as sin(pi min(v, 1 - v)), the same value
// without float's absolute error of ~4e-8 near the poles, where cos(lat) itself is small.
#include "mapping/common.glsl"

float latlongCosLat(float v) { return sin(ENV_PI * min(v, 1.0 - v)); }

float solidAngleDensity(const int format, float u, float v) {
    if (format == FORMAT_CUBE) {
        float a = 2.0 * u - 1.0, b = 2.0 * v - 1.0, q = 1.0 + a * a + b * b;
        return 4.0 / (q * sqrt(q));
    }
    if (format == FORMAT_LATLONG) return 2.0 * ENV_PI * ENV_PI * latlongCosLat(v);
    if (format == FORMAT_SPHERE) {
        float X = 2.0 * u - 1.0, Y = 1.0 - 2.0 * v;
        return X * X + Y * Y <= 1.0 ? 16.0 : 0.0;
    }
    float X = 2.0 * u - 1.0, Y = 1.0 - 2.0 * v, r2 = X * X + Y * Y;
    return r2 <= 1.0 ? 16.0 / ((1.0 + r2) * (1.0 + r2)) : 0.0;
}

// (maxPerRad, minPerRad) of detail::TexelDensity.
vec2 texelDensity(const int format, int w, int h, float u, float v) {
    if (format == FORMAT_CUBE) {
        float a = 2.0 * u - 1.0, b = 2.0 * v - 1.0, q = 1.0 + a * a + b * b;
        return vec2(0.5 * float(w) * q, 0.5 * float(w) * sqrt(q));
    }
    if (format == FORMAT_LATLONG) {
        float c = max(latlongCosLat(v), 1e-12);
        float along = float(w) / (2.0 * ENV_PI * c), across = float(h) / ENV_PI;
        return vec2(max(along, across), min(along, across));
    }
    if (format == FORMAT_SPHERE) {
        float X = 2.0 * u - 1.0, Y = 1.0 - 2.0 * v;
        float c = sqrt(max(1e-24, 1.0 - min(1.0, X * X + Y * Y)));  // cos(theta/2)
        return vec2(0.25 * float(w) / c, 0.25 * float(w) * c);
    }
    float X = 2.0 * u - 1.0, Y = 1.0 - 2.0 * v, r2 = X * X + Y * Y;
    float d = 0.25 * float(w) * (1.0 + r2);
    return vec2(d, d);
}
