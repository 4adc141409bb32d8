// Pieces of the preview shared by its vertex and fragment shaders, mirroring
// libenvmap/src/preview/geometry.cpp and preview_internal.h.
#include "generated/constants.glsl"  // TORUS_MAJOR, TORUS_MINOR
const float PREVIEW_PI = 3.14159265358979323846;

// Bilinear lookup of channel 0 with repeat wrap, texel centres at (i + 1/2) / n
// (preview::sampleRepeat), with float weights.
float sampleRepeat(sampler2D s, vec2 uv) {
    ivec2 n = textureSize(s, 0);
    vec2 t = uv * vec2(n) - 0.5;
    vec2 f0 = floor(t), f = t - f0;
    vec2 w0 = f0 - vec2(n) * floor(f0 / vec2(n));  // f0 mod n, exact for integers below 2^24
    int x0 = clamp(int(w0.x), 0, n.x - 1), y0 = clamp(int(w0.y), 0, n.y - 1);
    int x1 = x0 + 1 == n.x ? 0 : x0 + 1, y1 = y0 + 1 == n.y ? 0 : y0 + 1;
    float a = texelFetch(s, ivec2(x0, y0), 0).r, b = texelFetch(s, ivec2(x1, y0), 0).r;
    float c = texelFetch(s, ivec2(x0, y1), 0).r, d = texelFetch(s, ivec2(x1, y1), 0).r;
    return (1.0 - f.y) * ((1.0 - f.x) * a + f.x * b) + f.y * ((1.0 - f.x) * c + f.x * d);
}
