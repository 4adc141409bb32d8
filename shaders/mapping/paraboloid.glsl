// Dual-paraboloid map, mirroring libenvmap/include/envmap/mapping/paraboloid.h line for line
// (Heidrich and Seidel 1998, section 3).
#define PARABOLOID_FRONT 0
#define PARABOLOID_BACK 1

FaceUV paraboloidToFace(vec3 d) {
    vec3 r;
    if (!safeNormalize(d, r)) return FaceUV(0, 0.5, 0.5);
    int half_ = (r.z >= 0.0) ? PARABOLOID_FRONT : PARABOLOID_BACK;
    float den = 1.0 + abs(r.z);
    return FaceUV(half_, (r.x / den + 1.0) * 0.5, (1.0 - r.y / den) * 0.5);
}

vec2 paraboloidToDisk(float u, float v) { return vec2(2.0 * u - 1.0, 1.0 - 2.0 * v); }

bool paraboloidInDomain(float u, float v) {
    vec2 p = paraboloidToDisk(u, v);
    return p.x * p.x + p.y * p.y <= 1.0;
}

vec3 paraboloidToDirection(int half_, float u, float v) {
    vec2 p = paraboloidToDisk(u, v);
    float rho2 = p.x * p.x + p.y * p.y;
    float s = 1.0 / (1.0 + rho2);
    float z = (1.0 - rho2) * s;
    return vec3(2.0 * p.x * s, 2.0 * p.y * s, half_ == PARABOLOID_FRONT ? z : -z);
}

// dOmega / (du dv) and (maxPerRad, minPerRad) texels per radian: Mapping::solidAngleDensity and
// Mapping::texelDensity of mapping/paraboloid.h.
float paraboloidSolidAngleDensity(float u, float v) {
    vec2 p = paraboloidToDisk(u, v);
    float r2 = p.x * p.x + p.y * p.y;
    return r2 <= 1.0 ? 16.0 / ((1.0 + r2) * (1.0 + r2)) : 0.0;
}

vec2 paraboloidTexelDensity(int w, int h, float u, float v) {
    vec2 p = paraboloidToDisk(u, v);
    float d = 0.25 * float(w) * (1.0 + p.x * p.x + p.y * p.y);
    return vec2(d, d);
}
