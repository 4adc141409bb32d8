// Pieces shared by the two octahedral maps, mirroring libenvmap/include/envmap/mapping/common.h
// (foldOctahedralSquare, toOctahedralFrame, fromOctahedralFrame).

vec2 foldOctahedralSquare(float u, float v) {
    if (u < 0.0) { u = -u; v = 1.0 - v; }
    else if (u > 1.0) { u = 2.0 - u; v = 1.0 - v; }
    if (v < 0.0) { u = 1.0 - u; v = -v; }
    else if (v > 1.0) { u = 1.0 - u; v = 2.0 - v; }
    return vec2(u, v);
}

vec3 toOctahedralFrame(vec3 d) { return vec3(-d.z, d.x, d.y); }
vec3 fromOctahedralFrame(vec3 p) { return vec3(p.y, p.z, -p.x); }

// std::copysign(a, s) for a >= 0, except that s = -0 gives +a (GLSL cannot see the sign of
// zero portably; both signs give the same point on the fold lines where it matters).
float octCopysign(float a, float s) { return s < 0.0 ? -a : a; }

// (|s|, |t|) folded across the diamond |s| + |t| = 1 into the upper half (texel densities).
vec2 octUpperHalf(float u, float v) {
    float a = min(1.0, abs(2.0 * u - 1.0)), b = min(1.0, abs(2.0 * v - 1.0));
    if (a + b > 1.0) return vec2(1.0 - b, 1.0 - a);
    return vec2(a, b);
}

// densityFromJacobian (common.h): texels per radian along the densest and sparsest directions.
vec2 densityFromJacobian(float f, float det, int w) {
    float disc = sqrt(max(0.0, f * f - 4.0 * det * det));
    float big = sqrt(0.5 * (f + disc)), small = det / max(big, 1e-30);
    return vec2(0.5 * float(w) / max(small, 1e-30), 0.5 * float(w) / max(big, 1e-30));
}
