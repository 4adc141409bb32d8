// Cube map, mirroring libenvmap/include/envmap/mapping/cube.h line for line (OpenGL 4.5
// section 8.13, table 8.19; ties go to X before Y before Z).
#define CUBE_POS_X 0
#define CUBE_NEG_X 1
#define CUBE_POS_Y 2
#define CUBE_NEG_Y 3
#define CUBE_POS_Z 4
#define CUBE_NEG_Z 5

FaceUV cubeToFace(vec3 d) {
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
    return FaceUV(face, (sc / ma + 1.0) * 0.5, (tc / ma + 1.0) * 0.5);
}

vec3 cubeToCubePoint(int face, float u, float v) {
    float sc = 2.0 * u - 1.0, tc = 2.0 * v - 1.0;
    switch (face) {
        case CUBE_POS_X: return vec3(1.0, -tc, -sc);
        case CUBE_NEG_X: return vec3(-1.0, -tc, sc);
        case CUBE_POS_Y: return vec3(sc, 1.0, tc);
        case CUBE_NEG_Y: return vec3(sc, -1.0, -tc);
        case CUBE_POS_Z: return vec3(sc, -tc, 1.0);
        default:         return vec3(-sc, -tc, -1.0);
    }
}

vec3 cubeToDirection(int face, float u, float v) { return normalize(cubeToCubePoint(face, u, v)); }

bool cubeInDomain(float u, float v) { return u >= 0.0 && u <= 1.0 && v >= 0.0 && v <= 1.0; }

// dOmega / (du dv) and (maxPerRad, minPerRad) texels per radian: Mapping::solidAngleDensity and
// Mapping::texelDensity of mapping/cube.h.
float cubeSolidAngleDensity(float u, float v) {
    float a = 2.0 * u - 1.0, b = 2.0 * v - 1.0, q = 1.0 + a * a + b * b;
    return 4.0 / (q * sqrt(q));
}

vec2 cubeTexelDensity(int w, int h, float u, float v) {
    float a = 2.0 * u - 1.0, b = 2.0 * v - 1.0, q = 1.0 + a * a + b * b;
    return vec2(0.5 * float(w) * q, 0.5 * float(w) * sqrt(q));
}
