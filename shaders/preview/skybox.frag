// The skybox: the environment at the (perspective-correct) view direction, level 0.
// Variant defines: FORMAT, BLEND (lookup.glsl).
#include "preview/lookup.glsl"

in vec3 vDir;
uniform float uBlend;
layout(location = 0) out vec4 oColor;

void main() {
    vec3 d = normalize(vDir);
    oColor = vec4(envBlend(d, d, 0.0, uBlend), 1.0);
}
