// Equi-angular cube map, mirroring libenvmap/include/envmap/mapping/eac.h line for line: the
// cube's faces (mapping/cube.glsl) with face angles a = (4 / pi) atan(sc / |ma|).

FaceUV eacToFace(vec3 d) {
    float ax = abs(d.x), ay = abs(d.y), az = abs(d.z);
    if (!allFinite(vec3(ax, ay, az))) return FaceUV(CUBE_POS_X, 0.5, 0.5);
    int face;
    float sc, tc, ma;
    if (ax >= ay && ax >= az) {
        if (ax == 0.0) return FaceUV(CUBE_POS_X, 0.5, 0.5);
        ma = ax;
        if (d.x > 0.0) { face = CUBE_POS_X; sc = -d.z; tc = -d.y; }
        else           { face = CUBE_NEG_X; sc = d.z;  tc = -d.y; }
    } else if (ay >= az) {
        ma = ay;
        if (d.y > 0.0) { face = CUBE_POS_Y; sc = d.x; tc = d.z; }
        else           { face = CUBE_NEG_Y; sc = d.x; tc = -d.z; }
    } else {
        ma = az;
        if (d.z > 0.0) { face = CUBE_POS_Z; sc = d.x;  tc = -d.y; }
        else           { face = CUBE_NEG_Z; sc = -d.x; tc = -d.y; }
    }
    float k = 4.0 / ENV_PI;
    float a = clamp(k * atan(sc, ma), -1.0, 1.0), b = clamp(k * atan(tc, ma), -1.0, 1.0);
    return FaceUV(face, (a + 1.0) * 0.5, (b + 1.0) * 0.5);
}

vec3 eacExtendedPoint(int face, float u, float v) {
    float x = 0.25 * ENV_PI * (2.0 * u - 1.0), y = 0.25 * ENV_PI * (2.0 * v - 1.0);
    float cx = cos(x), cy = cos(y);
    float sc = sin(x) * cy, tc = cx * sin(y), ma = cx * cy;
    switch (face) {
        case CUBE_POS_X: return vec3(ma, -tc, -sc);
        case CUBE_NEG_X: return vec3(-ma, -tc, sc);
        case CUBE_POS_Y: return vec3(sc, ma, tc);
        case CUBE_NEG_Y: return vec3(sc, -ma, -tc);
        case CUBE_POS_Z: return vec3(sc, -tc, ma);
        default:         return vec3(-sc, -tc, -ma);
    }
}

vec3 eacToDirection(int face, float u, float v) { return normalize(eacExtendedPoint(face, u, v)); }

// Mapping::solidAngleDensity and Mapping::texelDensity (eac::jacobian).
vec2 eacJacobian(float u, float v) {
    float s = tan(0.25 * ENV_PI * (2.0 * u - 1.0)), t = tan(0.25 * ENV_PI * (2.0 * v - 1.0));
    float q = 1.0 + s * s + t * t;
    float al = 0.25 * ENV_PI * (1.0 + s * s), be = 0.25 * ENV_PI * (1.0 + t * t);
    return vec2((al * al * (1.0 + t * t) + be * be * (1.0 + s * s)) / (q * q), al * be / (q * sqrt(q)));
}

float eacSolidAngleDensity(float u, float v) { return 4.0 * eacJacobian(u, v).y; }

vec2 eacTexelDensity(int w, int h, float u, float v) {
    vec2 j = eacJacobian(u, v);
    return densityFromJacobian(j.x, j.y, w);
}
