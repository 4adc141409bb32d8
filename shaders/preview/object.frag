// The object's shading, mirroring the CPU renderer (libenvmap/src/preview/preview_cpu.cpp).
//
// Variant defines:
//   FORMAT, BLEND  lookup.glsl
//   OBJECT    0 a mesh (interpolated normals), 1 the analytic sphere, 2 the analytic torus:
//             the mesh drawn is a proxy enclosing the surface; each fragment intersects the
//             surface along its view ray (the near root where the proxy faces the eye, the far
//             one where it faces away, so that mask cut-outs show the inside) and writes its depth
//   MATERIAL  0 mirror, 1 Fresnel (Schlick), 2 glossy (uLod), 3 matcap (eye-frame lookup),
//             4 ggx (the GGX chain uSpec at uLod)
//   BRDF      ggx: times F0 A + B of the DFG table (the split sum, Karis 2013)
//   MASK      discard where the mask (channel 0, bilinear, repeat) < 0.5
//   RIPPLE    a ripple on the reflection direction (docs/preview.md)
#include "preview/common.glsl"
#include "preview/lookup.glsl"

in vec3 vPos;
in vec3 vNormal;
in vec2 vUv;

uniform vec3 uEye;
uniform mat4 uViewProj;
uniform mat3 uToEye;    // world -> eye frame (matcap)
uniform float uLod;
uniform float uBlend;
uniform float uTime;
uniform vec3 uRipple;   // amplitude, frequency, speed
uniform vec3 uF0;
#if MASK
layout(binding = 2) uniform sampler2D uMask;
#endif

layout(location = 0) out vec4 oColor;

#if MATERIAL == 4
// preview::EnvChain::lookup over the GGX chain: levels at integer lod (mip levels of one
// cube texture, seamless bilinear), blended linearly here.
layout(binding = 4) uniform samplerCube uSpec;
uniform int uSpecLevels;
uniform float uRoughness;
uniform vec3 uSpecF0;
vec3 specLookup(vec3 d, float lod) {
    int last = uSpecLevels - 1;
    int k0 = clamp(int(floor(lod)), 0, last);
    float f = clamp(lod - float(k0), 0.0, 1.0);
    vec3 a = textureLod(uSpec, d, float(k0)).rgb;
    if (f == 0.0 || k0 == last) return a;
    return (1.0 - f) * a + f * textureLod(uSpec, d, float(k0 + 1)).rgb;
}
#if BRDF
// preview::dfgLookup: bilinear, float weights, clamped to the edge texels.
layout(binding = 5) uniform sampler2D uDfg;
vec2 dfgLookup(float nv, float r) {
    ivec2 n = textureSize(uDfg, 0);
    vec2 t = vec2(clamp(nv, 0.0, 1.0), clamp(r, 0.0, 1.0)) * vec2(n) - 0.5;
    vec2 f0 = floor(t), f = t - f0;
    int x0 = clamp(int(f0.x), 0, n.x - 1), x1 = clamp(int(f0.x) + 1, 0, n.x - 1);
    int y0 = clamp(int(f0.y), 0, n.y - 1), y1 = clamp(int(f0.y) + 1, 0, n.y - 1);
    vec2 a = texelFetch(uDfg, ivec2(x0, y0), 0).rg, b = texelFetch(uDfg, ivec2(x1, y0), 0).rg;
    vec2 c = texelFetch(uDfg, ivec2(x0, y1), 0).rg, e = texelFetch(uDfg, ivec2(x1, y1), 0).rg;
    return (1.0 - f.y) * ((1.0 - f.x) * a + f.x * b) + f.y * ((1.0 - f.x) * c + f.x * e);
}
#endif
#endif

#if OBJECT == 2
float torusDistance(vec3 p) { return length(vec2(length(p.xz) - TORUS_MAJOR, p.y)) - TORUS_MINOR; }

// torusNextRoot in preview_cpu.cpp: sphere tracing then bisection.
bool torusRoot(vec3 o, vec3 d, float t, float tEnd, out float root) {
    root = 0.0;
    float s = torusDistance(o + t * d);
    for (int i = 0; i < 512; ++i) {
        float tn = t + max(abs(s), 1e-4);
        if (tn > tEnd) return false;
        float sn = torusDistance(o + tn * d);
        if ((s > 0.0) != (sn > 0.0)) {
            float a = t, b = tn;
            for (int k = 0; k < 24; ++k) {
                float m = 0.5 * (a + b);
                if ((torusDistance(o + m * d) > 0.0) == (s > 0.0)) a = m;
                else b = m;
            }
            root = 0.5 * (a + b);
            return true;
        }
        t = tn;
        s = sn;
    }
    return false;
}
#endif

#if RIPPLE
// preview::ripple: Duff et al. 2017's basis perpendicular to r.
vec3 ripple(vec3 r, vec2 uv, float scale) {
    if (scale == 0.0) return r;
    float phase = uRipple.y * length(uv - vec2(0.5)) + uRipple.z * uTime;
    float sgn = r.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (sgn + r.z), b = r.x * r.y * a;
    vec3 e1 = vec3(1.0 + sgn * r.x * r.x * a, sgn * b, -sgn * r.x);
    vec3 e2 = vec3(b, sgn + r.y * r.y * a, -r.y);
    return normalize(r + (uRipple.x / 1000.0) * scale * (sin(phase) * e1 + cos(phase) * e2));
}
#endif

void main() {
    vec3 d = normalize(vPos - uEye);
    vec3 p, n;
    vec2 uv;
#if OBJECT == 0
    p = vPos;
    n = normalize(vNormal);
    uv = vUv;
#else
    bool front = dot(vNormal, d) < 0.0;
#if OBJECT == 1
    float b = dot(uEye, d), c = dot(uEye, uEye) - 1.0, disc = b * b - c;
    if (disc < 0.0) discard;
    float q = sqrt(disc);
    float t = front ? -b - q : -b + q;
    if (t <= 0.0) discard;
    p = uEye + t * d;
    n = normalize(p);
    FaceUV f = latlongToFace(n);
    uv = vec2(f.u, f.v);
#else
    float t0 = dot(vPos - uEye, d), root;
    float t;
    if (front) {
        if (!torusRoot(uEye, d, t0, t0 + 0.5, root)) discard;
        t = root;
    } else {
        if (!torusRoot(vPos, -d, 0.0, min(0.5, t0), root)) discard;
        t = t0 - root;
    }
    p = uEye + t * d;
    float h = length(p.xz);
    vec3 e = h > 0.0 ? vec3(p.x / h, 0.0, p.z / h) : vec3(1.0, 0.0, 0.0);
    n = normalize(p - TORUS_MAJOR * e);
    float theta = atan(p.y, h - TORUS_MAJOR);
    if (theta < 0.0) theta += 2.0 * PREVIEW_PI;
    uv = vec2(0.5 - atan(p.x, p.z) / (2.0 * PREVIEW_PI), theta / (2.0 * PREVIEW_PI));
#endif
    vec4 clip = uViewProj * vec4(p, 1.0);
    gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;
#endif
#if MASK
    if (sampleRepeat(uMask, uv) < 0.5) discard;
#endif
    if (dot(n, d) > 0.0) n = -n;  // two-sided
    float cosTheta = -dot(n, d);
    vec3 r = d - 2.0 * dot(d, n) * n;
#if MATERIAL == 3
    r = uToEye * r;
#endif
    vec3 r1 = r, r2 = r;
#if RIPPLE
#if BLEND
    r1 = ripple(r, uv, uBlend);
    r2 = ripple(r, uv, 1.0 - uBlend);
#else
    r1 = ripple(r, uv, 1.0);
#endif
#endif
#if MATERIAL == 4
    vec3 l = specLookup(r1, uLod);
#if BRDF
    vec2 ab = dfgLookup(cosTheta, uRoughness);
    l *= uSpecF0 * ab.x + vec3(ab.y);
#endif
#else
    vec3 l = envBlend(r1, r2, uLod, uBlend);
#endif
#if MATERIAL == 1
    l *= uF0 + (vec3(1.0) - uF0) * pow(clamp(1.0 - cosTheta, 0.0, 1.0), 5.0);
#endif
    oColor = vec4(l, 1.0);
}
