// The object: world-space vertices (the object sits at the origin, no model transform).
// With DISPLACE, each vertex moves along its normal by uAmount x h(uv) and its normal is
// rebuilt from the displaced tangents (preview::displaceMesh, geometry.cpp):
//   P' = P + a h N,  N' = normalize((P_u + a h_u N) x (P_v + a h_v N)), on N's side,
// with h_u, h_v central differences of one texel (the normal follows the displaced surface,
// not only the position).
// Variant defines: DISPLACE (0/1).
#include "preview/common.glsl"

layout(location = 0) in vec3 aPos;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec2 aUv;
layout(location = 3) in vec3 aDu;
layout(location = 4) in vec3 aDv;

uniform mat4 uViewProj;
out vec3 vPos;
out vec3 vNormal;
out vec2 vUv;

#if DISPLACE
layout(binding = 3) uniform sampler2D uDisplace;
uniform float uAmount;
#endif

void main() {
    vec3 p = aPos, n = aNormal;
#if DISPLACE
    ivec2 sz = textureSize(uDisplace, 0);
    float eu = 1.0 / float(sz.x), ev = 1.0 / float(sz.y);
    float h = sampleRepeat(uDisplace, aUv);
    float hu = (sampleRepeat(uDisplace, aUv + vec2(eu, 0.0)) - sampleRepeat(uDisplace, aUv - vec2(eu, 0.0))) / (2.0 * eu);
    float hv = (sampleRepeat(uDisplace, aUv + vec2(0.0, ev)) - sampleRepeat(uDisplace, aUv - vec2(0.0, ev))) / (2.0 * ev);
    p = aPos + uAmount * h * aNormal;
    vec3 c = cross(aDu + uAmount * hu * aNormal, aDv + uAmount * hv * aNormal);
    float len = length(c);
    if (length(aDu) < 1e-6 || length(aDv) < 1e-6 || !(len > 1e-12)) n = aNormal;
    else n = (dot(c, aNormal) < 0.0 ? -c : c) / len;
#endif
    vPos = p;
    vNormal = n;
    vUv = aUv;
    gl_Position = uViewProj * vec4(p, 1.0);
}
