// The two blends of EnvSampler (libenvmap/src/sampler.cpp) that are not texel filtering,
// shared by the conversion's sampler (sampler.glsl: float weights over a SOURCE_PAD border)
// and the preview's lookup (preview/lookup.glsl: the texture unit over a one-texel border).
// n is the face width in texels of the map (or level) being read.
#include "mapping/dispatch.glsl"

// Paraboloid seam: within one rim texel of z = 0 (|z| < 1/n) the halves blend linearly in z.
// True inside the band, with nd the unit direction and t the front half's weight.
bool paraboloidSeam(vec3 d, int n, out vec3 nd, out float t) {
    float band = 1.0 / float(n);
    t = 0.0;
    if (!(safeNormalize(d, nd) && abs(nd.z) < band)) return false;
    t = (nd.z + band) / (2.0 * band);
    return true;
}

// (u, v) of unit direction nd on paraboloid half `half_`, whether or not it lies inside it.
vec2 paraboloidHalfUV(int half_, vec3 nd) {
    float den = 1.0 + (half_ == PARABOLOID_FRONT ? nd.z : -nd.z);
    return vec2((nd.x / den + 1.0) * 0.5, (1.0 - nd.y / den) * 0.5);
}

vec4 paraboloidSeamBlend(vec4 front, vec4 back, float t) { return back + t * (front - back); }

// Sphere map rim: in the outermost texel ring (rho > 1 - 1/n) the value o at (u, v) blends
// linearly to the rim value, reached at rho = 1.
vec4 sphereRimBlend(vec4 o, vec4 rim, float u, float v, int n) {
    vec2 p = sphereToDisk(u, v);
    float rho = sqrt(p.x * p.x + p.y * p.y), rho0 = max(0.0, 1.0 - 1.0 / float(n));
    if (rho > rho0) {
        float t = min(1.0, (rho - rho0) / (1.0 - rho0));
        o += t * (rim - o);
    }
    return o;
}
