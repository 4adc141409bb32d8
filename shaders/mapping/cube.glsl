// Cube map, mirroring libenvmap/include/envmap/mapping/cube.h line for line (OpenGL 4.5
// section 8.13, table 8.19; ties go to X before Y before Z).
#define CUBE_POS_X 0
#define CUBE_NEG_X 1
#define CUBE_POS_Y 2
#define CUBE_NEG_Y 3
#define CUBE_POS_Z 4
#define CUBE_NEG_Z 5

// faceAxes: the face of a direction and its table coordinates sc, tc and |ma| (ma = 0: the
// zero or a non-finite vector, given the centre of +X).
struct CubeAxes {
    int face;
    float sc, tc, ma;
};

CubeAxes cubeFaceAxes(vec3 d) {
    float ax = abs(d.x), ay = abs(d.y), az = abs(d.z);
    if (!allFinite(vec3(ax, ay, az))) return CubeAxes(CUBE_POS_X, 0.0, 0.0, 0.0);
    if (ax >= ay && ax >= az) {
        if (ax == 0.0) return CubeAxes(CUBE_POS_X, 0.0, 0.0, 0.0);
        if (d.x > 0.0) return CubeAxes(CUBE_POS_X, -d.z, -d.y, ax);
        return CubeAxes(CUBE_NEG_X, d.z, -d.y, ax);
    }
    if (ay >= az) {
        if (d.y > 0.0) return CubeAxes(CUBE_POS_Y, d.x, d.z, ay);
        return CubeAxes(CUBE_NEG_Y, d.x, -d.z, ay);
    }
    if (d.z > 0.0) return CubeAxes(CUBE_POS_Z, d.x, -d.y, az);
    return CubeAxes(CUBE_NEG_Z, -d.x, -d.y, az);
}

FaceUV cubeToFace(vec3 d) {
    CubeAxes f = cubeFaceAxes(d);
    if (f.ma == 0.0) return FaceUV(CUBE_POS_X, 0.5, 0.5);
    return FaceUV(f.face, (f.sc / f.ma + 1.0) * 0.5, (f.tc / f.ma + 1.0) * 0.5);
}

// pointOfFaceCoordinates: ma * (the face's axis) + sc * (its s axis) + tc * (its t axis).
vec3 cubePointOfFaceCoordinates(int face, float sc, float tc, float ma) {
    switch (face) {
        case CUBE_POS_X: return vec3(ma, -tc, -sc);
        case CUBE_NEG_X: return vec3(-ma, -tc, sc);
        case CUBE_POS_Y: return vec3(sc, ma, tc);
        case CUBE_NEG_Y: return vec3(sc, -ma, -tc);
        case CUBE_POS_Z: return vec3(sc, -tc, ma);
        default:         return vec3(-sc, -tc, -ma);
    }
}

vec3 cubeToCubePoint(int face, float u, float v) { return cubePointOfFaceCoordinates(face, 2.0 * u - 1.0, 2.0 * v - 1.0, 1.0); }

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
