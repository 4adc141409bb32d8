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
