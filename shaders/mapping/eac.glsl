// Equi-angular cube map, mirroring libenvmap/include/envmap/mapping/eac.h line for line: the
// cube's faces (mapping/cube.glsl) with face angles a = (4 / pi) atan(sc / |ma|).

FaceUV eacToFace(vec3 d) {
    CubeAxes f = cubeFaceAxes(d);
    if (f.ma == 0.0) return FaceUV(CUBE_POS_X, 0.5, 0.5);
    float k = 4.0 / ENV_PI;
    float a = clamp(k * atan(f.sc, f.ma), -1.0, 1.0), b = clamp(k * atan(f.tc, f.ma), -1.0, 1.0);
    return FaceUV(f.face, (a + 1.0) * 0.5, (b + 1.0) * 0.5);
}

vec3 eacExtendedPoint(int face, float u, float v) {
    float x = 0.25 * ENV_PI * (2.0 * u - 1.0), y = 0.25 * ENV_PI * (2.0 * v - 1.0);
    float cx = cos(x), cy = cos(y);
    return cubePointOfFaceCoordinates(face, sin(x) * cy, cx * sin(y), cx * cy);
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
