// Raster baker, fragment stage: the shared shading model (shading.glsl) at the visible
// surface; alpha 1 = front seen, 2 = back seen (0, the clear value, = background, which the
// CPU composites with the same EnvSampler lookup as the ray tracer).
//
// Variant defines: LIGHTS (1: the light buffer is read), TEXTURES (1: materials may have
// base-colour / emission textures).
#include "bake/shading.glsl"

in vec3 gPosition;
in vec3 gNormal;
in vec2 gUv;
flat in vec3 gGeometric;

uniform vec3 uProbe;
uniform vec3 uBaseColor;
uniform vec3 uEmissive;
uniform vec3 uAmbient;
#if LIGHTS
uniform int uLightCount;
layout(std430, binding = 0) readonly buffer Lights { BakeLight lights[]; };
#endif
#if TEXTURES
uniform bool uHasBaseTexture;
uniform bool uHasEmissiveTexture;
layout(binding = 0) uniform sampler2D uBaseTexture;
layout(binding = 1) uniform sampler2D uEmissiveTexture;
#endif

layout(location = 0) out vec4 outColor;

void main() {
    vec3 dir = gPosition - uProbe;
    vec3 ng = gGeometric;
    float nl = length(gNormal);
    vec3 n = nl > 0.0 ? gNormal / nl : ng;
    float back = 0.0;
    if (dot(ng, dir) > 0.0) {  // faceTowards: both sides are seen and lit
        n = -n;
        back = 1.0;
    }
    vec3 base = uBaseColor;
    vec3 emissive = uEmissive;
#if TEXTURES
    if (uHasBaseTexture) base *= texture(uBaseTexture, gUv).rgb;
    if (uHasEmissiveTexture) emissive *= texture(uEmissiveTexture, gUv).rgb;
#endif
    vec3 lightSum = vec3(0.0);
#if LIGHTS
    for (int i = 0; i < uLightCount; ++i) lightSum += lightTerm(lights[i], gPosition, n);
#endif
    outColor = vec4(shade(base, emissive, lightSum, uAmbient), 1.0 + back);
}
