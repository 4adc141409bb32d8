// Equal-area octahedral map (Clarberg 2008, pbrt-v4's orientation), mirroring
// libenvmap/include/envmap/mapping/octahedral_equal_area.h line for line.

FaceUV octahedralEqualAreaToFace(vec3 d) {
    vec3 n;
    if (!safeNormalize(d, n)) return FaceUV(0, 0.5, 0.5);
    vec3 p = toOctahedralFrame(n);
    float ax = abs(p.x), ay = abs(p.y), az = abs(p.z);
    float r = sqrt((ax * ax + ay * ay) / (1.0 + az));
    float a = 0.0, b = 0.0;
    if (r > 0.0) {
        float k = r * (2.0 / ENV_PI);
        a = k * atan(ax, ay);
        b = k * atan(ay, ax);
    }
    if (p.z < 0.0) {
        float a0 = a;
        a = 1.0 - b;
        b = 1.0 - a0;
    }
    float s = octCopysign(a, p.x), t = octCopysign(b, p.y);
    return FaceUV(0, (s + 1.0) * 0.5, (t + 1.0) * 0.5);
}

vec3 octahedralEqualAreaToDirection(float u, float v) {
    vec2 f = foldOctahedralSquare(u, v);
    float s = 2.0 * f.x - 1.0, t = 2.0 * f.y - 1.0;
    float as = min(1.0, abs(s)), at = min(1.0, abs(t));
    bool upper = as + at <= 1.0;
    float a = upper ? as : 1.0 - at, b = upper ? at : 1.0 - as;
    float r = a + b;
    float q = upper ? (1.0 - as) - at : (as - 1.0) + at;
    float z = q * (1.0 + r);
    float phi = r > 0.0 ? (ENV_PI / 2.0) * (b / r) : 0.0;
    float sinTheta = r * sqrt(1.0 + z);
    vec3 p = vec3(octCopysign(sinTheta * cos(phi), s), octCopysign(sinTheta * sin(phi), t), upper ? z : -z);
    return fromOctahedralFrame(p);
}

// Mapping::solidAngleDensity and Mapping::texelDensity.
float octahedralEqualAreaSolidAngleDensity(float u, float v) { return 4.0 * ENV_PI; }

vec2 octahedralEqualAreaTexelDensity(int w, int h, float u, float v) {
    vec2 ab = octUpperHalf(u, v);
    float r = ab.x + ab.y, r2 = r * r;
    float q = r > 0.0 ? (ab.x * ab.x + ab.y * ab.y) / r2 : 0.5;
    float f = 8.0 / (2.0 - r2) + (2.0 - r2) * (ENV_PI * ENV_PI / 4.0) * q;
    return densityFromJacobian(f, ENV_PI, w);
}
