// Sphere map (GL_SPHERE_MAP), mirroring libenvmap/include/envmap/mapping/sphere.h line for
// line, including the robust form near the rim direction -Z.

FaceUV sphereToFace(vec3 d) {
    vec3 r;
    if (!safeNormalize(d, r)) return FaceUV(0, 0.5, 0.5);
    float X, Y;
    if (r.z >= 0.0) {
        float m = 2.0 * sqrt(2.0 * (1.0 + r.z));
        X = 2.0 * r.x / m;
        Y = 2.0 * r.y / m;
    } else {
        // Near -Z: rho = sin(theta/2) without cancellation, the in-disk direction from (rx, ry).
        float rho = sqrt((1.0 - r.z) * 0.5);
        float s = max(abs(r.x), abs(r.y));
        if (s == 0.0) { X = 1.0; Y = 0.0; }
        else {
            float a = r.x / s, b = r.y / s, h = envHypot(a, b);
            X = rho * (a / h);
            Y = rho * (b / h);
        }
    }
    return FaceUV(0, (X + 1.0) * 0.5, (1.0 - Y) * 0.5);
}

vec2 sphereToDisk(float u, float v) { return vec2(2.0 * u - 1.0, 1.0 - 2.0 * v); }

bool sphereInDomain(float u, float v) {
    vec2 p = sphereToDisk(u, v);
    return p.x * p.x + p.y * p.y <= 1.0;
}

vec3 sphereToDirection(float u, float v) {
    vec2 p = sphereToDisk(u, v);
    float rho2 = min(1.0, p.x * p.x + p.y * p.y);
    float nz = sqrt(1.0 - rho2);
    vec3 r = vec3(2.0 * p.x * nz, 2.0 * p.y * nz, 1.0 - 2.0 * rho2);
    return normalize(r);
}

// dOmega / (du dv) and (maxPerRad, minPerRad) texels per radian: Mapping::solidAngleDensity and
// Mapping::texelDensity of mapping/sphere.h.
float sphereSolidAngleDensity(float u, float v) {
    vec2 p = sphereToDisk(u, v);
    return p.x * p.x + p.y * p.y <= 1.0 ? 16.0 : 0.0;
}

vec2 sphereTexelDensity(int w, int h, float u, float v) {
    vec2 p = sphereToDisk(u, v);
    float c = sqrt(max(1e-24, 1.0 - min(1.0, p.x * p.x + p.y * p.y)));  // cos(theta/2)
    return vec2(0.25 * float(w) / c, 0.25 * float(w) * c);
}
