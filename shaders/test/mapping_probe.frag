// Evaluates one format's GLSL mapping on a texture of inputs, for tests/unit/test_gpu.cpp.
//   FORMAT   envmap::Format
//   MODE 0   input (x, y, z, -) direction  -> output (face, u, v, 0)      envToFace
//   MODE 1   input (face, u, v, -)         -> output (x, y, z, inDomain)  envToDirection
#include "mapping/dispatch.glsl"

layout(binding = 0) uniform sampler2D uInput;
layout(location = 0) out vec4 outValue;

void main() {
    vec4 i = texelFetch(uInput, ivec2(gl_FragCoord.xy), 0);
#if MODE == 0
    FaceUV p = envToFace(FORMAT, i.xyz);
    outValue = vec4(float(p.face), p.u, p.v, 0.0);
#else
    int face = int(i.x);
    outValue = vec4(envToDirection(FORMAT, face, i.y, i.z), envInDomain(FORMAT, i.y, i.z) ? 1.0 : 0.0);
#endif
}
