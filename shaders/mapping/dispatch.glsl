// envToFace / envToDirection / envInDomain for a format given as a compile-time constant
// (the variant's FORMAT_IN / FORMAT_OUT), like envmap::directionToFace etc. The switch on a
// constant is folded by the compiler: each variant keeps only its format's code.
#include "mapping/common.glsl"
#include "mapping/cube.glsl"
#include "mapping/latlong.glsl"
#include "mapping/sphere.glsl"
#include "mapping/paraboloid.glsl"
#include "mapping/octahedral_common.glsl"
#include "mapping/octahedral_equal_area.glsl"
#include "mapping/octahedral.glsl"
#include "mapping/eac.glsl"

FaceUV envToFace(const int format, vec3 d) {
    if (format == FORMAT_CUBE) return cubeToFace(d);
    if (format == FORMAT_LATLONG) return latlongToFace(d);
    if (format == FORMAT_SPHERE) return sphereToFace(d);
    if (format == FORMAT_OCTAHEDRAL_EQUAL_AREA) return octahedralEqualAreaToFace(d);
    if (format == FORMAT_OCTAHEDRAL) return octahedralToFace(d);
    if (format == FORMAT_EAC) return eacToFace(d);
    return paraboloidToFace(d);
}

vec3 envToDirection(const int format, int face, float u, float v) {
    if (format == FORMAT_CUBE) return cubeToDirection(face, u, v);
    if (format == FORMAT_LATLONG) return latlongToDirection(u, v);
    if (format == FORMAT_SPHERE) return sphereToDirection(u, v);
    if (format == FORMAT_OCTAHEDRAL_EQUAL_AREA) return octahedralEqualAreaToDirection(u, v);
    if (format == FORMAT_OCTAHEDRAL) return octahedralToDirection(u, v);
    if (format == FORMAT_EAC) return eacToDirection(face, u, v);
    return paraboloidToDirection(face, u, v);
}

bool envInDomain(const int format, float u, float v) {
    if (format == FORMAT_SPHERE) return sphereInDomain(u, v);
    if (format == FORMAT_PARABOLOID) return paraboloidInDomain(u, v);
    return u >= 0.0 && u <= 1.0 && v >= 0.0 && v <= 1.0;
}
