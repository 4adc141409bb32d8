// Local measures of a format given as a compile-time constant (the variant's FORMAT_IN /
// FORMAT_OUT): the solid-angle density dOmega/(du dv) and the texels per radian along a face's
// densest (x) and sparsest (y) directions. Each format's own file holds its formulas (the
// twins of Mapping::solidAngleDensity and Mapping::texelDensity); the branches on a constant
// fold away, as in dispatch.glsl.
#include "mapping/dispatch.glsl"

float solidAngleDensity(const int format, float u, float v) {
    if (format == FORMAT_CUBE) return cubeSolidAngleDensity(u, v);
    if (format == FORMAT_LATLONG) return latlongSolidAngleDensity(u, v);
    if (format == FORMAT_SPHERE) return sphereSolidAngleDensity(u, v);
    if (format == FORMAT_OCTAHEDRAL_EQUAL_AREA) return octahedralEqualAreaSolidAngleDensity(u, v);
    if (format == FORMAT_OCTAHEDRAL) return octahedralSolidAngleDensity(u, v);
    if (format == FORMAT_EAC) return eacSolidAngleDensity(u, v);
    return paraboloidSolidAngleDensity(u, v);
}

vec2 texelDensity(const int format, int w, int h, float u, float v) {
    if (format == FORMAT_CUBE) return cubeTexelDensity(w, h, u, v);
    if (format == FORMAT_LATLONG) return latlongTexelDensity(w, h, u, v);
    if (format == FORMAT_SPHERE) return sphereTexelDensity(w, h, u, v);
    if (format == FORMAT_OCTAHEDRAL_EQUAL_AREA) return octahedralEqualAreaTexelDensity(w, h, u, v);
    if (format == FORMAT_OCTAHEDRAL) return octahedralTexelDensity(w, h, u, v);
    if (format == FORMAT_EAC) return eacTexelDensity(w, h, u, v);
    return paraboloidTexelDensity(w, h, u, v);
}
