// Octahedral map (Engelhardt and Dachsbacher 2008; Cigolle et al., JCGT 2014), mirroring
// libenvmap/include/envmap/mapping/octahedral.h line for line.

FaceUV octahedralToFace(vec3 d) {
    vec3 n;
    if (!safeNormalize(d, n)) return FaceUV(0, 0.5, 0.5);
    vec3 p = toOctahedralFrame(n);
    float ax = abs(p.x), ay = abs(p.y), az = abs(p.z);
    float l1 = ax + ay + az;
    float a = ax / l1, b = ay / l1;
    if (p.z < 0.0) {
        a = (ax + az) / l1;
        b = (ay + az) / l1;
    }
    float s = octCopysign(a, p.x), t = octCopysign(b, p.y);
    return FaceUV(0, (s + 1.0) * 0.5, (t + 1.0) * 0.5);
}

vec3 octahedronPoint(float as, float at) {
    if (as + at <= 1.0) return vec3(as, at, (1.0 - as) - at);
    return vec3(1.0 - at, 1.0 - as, (1.0 - as) - at);
}

vec3 octahedralToDirection(float u, float v) {
    vec2 f = foldOctahedralSquare(u, v);
    float s = 2.0 * f.x - 1.0, t = 2.0 * f.y - 1.0;
    vec3 q = octahedronPoint(min(1.0, abs(s)), min(1.0, abs(t)));
    vec3 p = vec3(octCopysign(q.x, s), octCopysign(q.y, t), q.z);
    return fromOctahedralFrame(normalize(p));
}

// Mapping::solidAngleDensity and Mapping::texelDensity.
float octahedralSolidAngleDensity(float u, float v) {
    float l = length(octahedronPoint(min(1.0, abs(2.0 * u - 1.0)), min(1.0, abs(2.0 * v - 1.0))));
    return 4.0 / (l * l * l);
}

vec2 octahedralTexelDensity(int w, int h, float u, float v) {
    vec2 ab = octUpperHalf(u, v);
    vec3 p = vec3(ab.x, ab.y, (1.0 - ab.x) - ab.y);
    float l2 = dot(p, p), l = sqrt(l2);
    float ns = (ab.x - p.z) / l, nt = (ab.y - p.z) / l;
    float f = ((2.0 - ns * ns) + (2.0 - nt * nt)) / l2;
    return densityFromJacobian(f, 1.0 / (l2 * l), w);
}
