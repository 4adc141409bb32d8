// The bakers' shading model: a line-for-line mirror of libenvmap/src/bake/shading.h
// (evalLight, lightTerm, shade, faceTowards). Keep the two in step; docs/baking.md.
//
//   L = emissive + baseColour * (sum_i E_i * max(dot(N, L_i), 0) / pi + ambient)

const float kInvPi = 0.318309886183790671538;
const float kMinLightDistance2 = 1e-8;

// Light i: a = (colour x intensity, type: 0 directional, 1 point), b = (direction the light
// travels, or position, 0).
struct BakeLight {
    vec4 a;
    vec4 b;
};

// E_i max(N.L_i, 0) for a light at surface point p with unit normal n.
vec3 lightTerm(BakeLight l, vec3 p, vec3 n) {
    vec3 toLight;
    vec3 irradiance;
    if (l.a.w < 0.5) {
        toLight = -l.b.xyz;
        irradiance = l.a.rgb;
    } else {
        vec3 v = l.b.xyz - p;
        float d2 = max(dot(v, v), kMinLightDistance2);
        float d = sqrt(d2);
        toLight = v / d;
        irradiance = l.a.rgb / d2;
    }
    return irradiance * max(dot(n, toLight), 0.0);
}

vec3 shade(vec3 baseColor, vec3 emissive, vec3 lightSum, vec3 ambient) {
    return emissive + baseColor * (lightSum * kInvPi + ambient);
}
