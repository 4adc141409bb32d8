// Latitude-longitude map, mirroring libenvmap/include/envmap/mapping/latlong.h line for line
// (OpenEXR ImfEnvmap LatLongMap). GLSL's atan(y, x) is atan2.

FaceUV latlongToFace(vec3 d) {
    if (!allFinite(d)) return FaceUV(0, 0.5, 0.5);
    // Scale by the power of two nearest the largest component (exact), as the C++ does.
    float m = max(abs(d.x), max(abs(d.y), abs(d.z)));
    if (m > 0.0) {
        int e;
        frexp(m, e);
        d = ldexp(d, ivec3(-e));
    }
    float r = envHypot(d.x, d.z);
    if (r == 0.0 && d.y == 0.0) return FaceUV(0, 0.5, 0.5);
    float lat = atan(d.y, r);
    float lon = (r == 0.0) ? 0.0 : atan(d.x, d.z);
    return FaceUV(0, 0.5 - lon / (2.0 * ENV_PI), 0.5 - lat / ENV_PI);
}

vec3 latlongToDirection(float u, float v) {
    float lon = 2.0 * ENV_PI * (0.5 - u);
    float lat = ENV_PI * (0.5 - v);
    float cl = cos(lat);
    return vec3(sin(lon) * cl, sin(lat), cos(lon) * cl);
}

bool latlongInDomain(float u, float v) { return u >= 0.0 && u <= 1.0 && v >= 0.0 && v <= 1.0; }

// dOmega / (du dv) and (maxPerRad, minPerRad) texels per radian: Mapping::solidAngleDensity and
// Mapping::texelDensity of mapping/latlong.h. One deviation for float: cos(lat) =
// cos(pi (0.5 - v)) is computed as sin(pi min(v, 1 - v)), the same value without float's
// absolute error of ~4e-8 near the poles, where cos(lat) itself is small.
float latlongCosLat(float v) { return sin(ENV_PI * min(v, 1.0 - v)); }

float latlongSolidAngleDensity(float u, float v) { return 2.0 * ENV_PI * ENV_PI * latlongCosLat(v); }

vec2 latlongTexelDensity(int w, int h, float u, float v) {
    float c = max(latlongCosLat(v), 1e-12);
    float along = float(w) / (2.0 * ENV_PI * c), across = float(h) / ENV_PI;
    return vec2(max(along, across), min(along, across));
}
