// Raster baker, vertex stage: world position -> one cube face's clip space (docs/baking.md).
// The rows uSc, uTc, uMa give (sc, tc, ma) of OpenGL's cube face selection (OpenGL 4.5,
// table 8.19) for the direction from the probe, so NDC (x, y) = (sc, tc) / (ma * uScale):
// window x follows u, window y follows v (the stored row), exactly as cube::toFace.
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec2 aUv;

uniform vec3 uProbe;
uniform vec3 uSc;
uniform vec3 uTc;
uniform vec3 uMa;
uniform float uScale;   // 1 for the cell grid; size / (size - 1) for the node grid
uniform vec2 uDepth;    // clip z = uDepth.x * w + uDepth.y (near -> -1, far -> +1)

out vec3 vPosition;
out vec3 vNormal;
out vec2 vUv;

void main() {
    vec3 d = aPosition - uProbe;
    float w = dot(uMa, d);
    gl_Position = vec4(dot(uSc, d) / uScale, dot(uTc, d) / uScale, uDepth.x * w + uDepth.y, w);
    vPosition = aPosition;
    vNormal = aNormal;
    vUv = aUv;
}
