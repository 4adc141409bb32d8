// Environment lookups of the preview, mirroring preview::EnvChain::lookup
// (libenvmap/src/preview/preview.cpp) and EnvSampler (src/sampler.cpp) with the texture unit
// doing the bilinear filtering, through the format's own mapping:
//   cube        samplerCube (GL_TEXTURE_CUBE_MAP_SEAMLESS on the context)
//   lat-long    sampler2DArray, the lat-long formula (mapping/latlong.glsl)
//   sphere      sampler2DArray, the GL_SPHERE_MAP formula (mapping/sphere.glsl); the outermost
//               texel ring blends to the rim value, as EnvSampler does
//   paraboloid  sampler2DArray, one layer per half: front/back chosen by the sign of z
//               (mapping/paraboloid.glsl); within one rim texel of z = 0 the halves blend
//   eac         sampler2DArray, six layers per level (a GL cube texture would sample the
//               faces by the tangent, not the angle), the equi-angular mapping (mapping/eac.glsl)
//   octahedral  sampler2DArray, one layer, the square folded at its border
// The 2D formats carry a one-texel border per face and level (faceLookup), so bilinear taps
// across the seam, over a pole, or across a rim read what the CPU reads. Levels of the
// prefiltered chain are read at integer lod and blended linearly here (the texture unit's
// own lod blend has fewer fractional bits); cube levels are the texture's mip levels.
//
// Variant defines: FORMAT (FORMAT_*), BLEND (0/1: a second map of the same format and size).
#include "blends.glsl"

#if FORMAT == FORMAT_CUBE
layout(binding = 0) uniform samplerCube uEnv;
#if BLEND
layout(binding = 1) uniform samplerCube uEnv2;
#endif
#else
layout(binding = 0) uniform sampler2DArray uEnv;
#if BLEND
layout(binding = 1) uniform sampler2DArray uEnv2;
#endif
#endif

uniform int uLevels;               // levels of the chain (1 unless glossy)
uniform vec4 uRim[PREVIEW_MAX_LEVELS];     // sphere: the value at -Z of each level
uniform vec4 uRim2[PREVIEW_MAX_LEVELS];

#if FORMAT == FORMAT_CUBE
vec3 levelLookup(samplerCube s, vec4 rim, vec3 d, int level) { return textureLod(s, d, float(level)).rgb; }
#else
#if FORMAT == FORMAT_PARABOLOID
#define FACES 2
#elif FORMAT == FORMAT_EAC
#define FACES 6
#else
#define FACES 1
#endif
uniform ivec2 uLevelSize[PREVIEW_MAX_LEVELS];  // face width and height of each level, without the border

// Layer level * FACES + face holds that face of that level with a one-texel border of
// EnvSampler::fetch values (neighbouring texels across the lat-long seam and over the poles,
// guard values around the disks) in its top-left corner: every bilinear footprint the CPU
// reads is inside it, so the texture unit reads the same four texels.
vec4 faceLookup(sampler2DArray s, int face, float u, float v, int level) {
    vec2 n = vec2(uLevelSize[level]), t = vec2(textureSize(s, 0).xy);
    return textureLod(s, vec3((u * n.x + 1.0) / t.x, (v * n.y + 1.0) / t.y, float(level * FACES + face)), 0.0);
}

vec3 levelLookup(sampler2DArray s, vec4 rim, vec3 d, int level) {
    int n = uLevelSize[level].x;
#if FORMAT == FORMAT_PARABOLOID
    vec3 nd;
    float t;
    if (paraboloidSeam(d, n, nd, t)) {
        vec2 f = paraboloidHalfUV(PARABOLOID_FRONT, nd), b = paraboloidHalfUV(PARABOLOID_BACK, nd);
        vec4 front = faceLookup(s, PARABOLOID_FRONT, f.x, f.y, level), back = faceLookup(s, PARABOLOID_BACK, b.x, b.y, level);
        return paraboloidSeamBlend(front, back, t).rgb;
    }
#endif
    FaceUV p = envToFace(FORMAT, d);
    vec4 o = faceLookup(s, p.face, p.u, p.v, level);
#if FORMAT == FORMAT_SPHERE
    o = sphereRimBlend(o, rim, p.u, p.v, n);
#endif
    return o.rgb;
}
#endif

vec3 envLookup(vec3 d, float lod) {
    int last = uLevels - 1;
    int k0 = clamp(int(floor(lod)), 0, last);
    float f = clamp(lod - float(k0), 0.0, 1.0);
    vec3 a = levelLookup(uEnv, uRim[k0], d, k0);
    if (f == 0.0 || k0 == last) return a;
    return (1.0 - f) * a + f * levelLookup(uEnv, uRim[k0 + 1], d, k0 + 1);
}

#if BLEND
vec3 env2Lookup(vec3 d, float lod) {
    int last = uLevels - 1;
    int k0 = clamp(int(floor(lod)), 0, last);
    float f = clamp(lod - float(k0), 0.0, 1.0);
    vec3 a = levelLookup(uEnv2, uRim2[k0], d, k0);
    if (f == 0.0 || k0 == last) return a;
    return (1.0 - f) * a + f * levelLookup(uEnv2, uRim2[k0 + 1], d, k0 + 1);
}
#endif

// The two-map mix: (1 - w) L1(r1) + w L2(r2).
vec3 envBlend(vec3 r1, vec3 r2, float lod, float w) {
#if BLEND
    return (1.0 - w) * envLookup(r1, lod) + w * env2Lookup(r2, lod);
#else
    return envLookup(r1, lod);
#endif
}
