// The bakers' one shading model (docs/baking.md), in float as the GPU computes it. Mirrored
// line for line in shaders/bake/shading.glsl; keep the two in step.
//
//   L = emissive + baseColour * (sum_i E_i * max(dot(N, L_i), 0) / pi + ambient)
//
// A Lambertian BRDF baseColour / pi under punctual lights (KHR_lights_punctual units: lux
// for directional lights, candela for point lights with inverse-square falloff, glTF's
// `range` ignored), plus ambient = the background's mean radiance, which is the exact
// Lambertian response to a constant environment (irradiance pi * ambient times BRDF 1/pi).
// Textures: bilinear, as GL_LINEAR without mipmaps (OpenGL 4.5 core, 8.14.2), wrap per
// sampler; texel centres at (i + 1/2) / size, v down the stored image.
#pragma once

#include "envmap/image.h"
#include "envmap/mapping/cube.h"
#include "envmap/mapping/solid_angle.h"
#include "envmap/scene.h"

#include <algorithm>
#include <cmath>

namespace envmap::baking {

inline constexpr float kInvPi = 0.318309886183790671538f;
// Point lights closer than this (squared distance) are evaluated at this distance, so that a
// light on a surface gives a large finite value instead of Inf.
inline constexpr float kMinLightDistance2 = 1e-8f;

struct LightEval {
    Vec3f toLight{0.0f};      // unit vector from the point towards the light
    float distance = 0.0f;    // to the light; +inf for directional lights
    Vec3f irradiance{0.0f};   // at normal incidence (E_i)
};

inline LightEval evalLight(const SceneLight& l, const Vec3f& p) {
    LightEval e;
    if (l.type == LightType::Directional) {
        e.toLight = -l.direction;
        e.distance = INFINITY;
        e.irradiance = l.color;
    } else {
        const Vec3f v = l.position - p;
        const float d2 = std::max(glm::dot(v, v), kMinLightDistance2);
        const float d = std::sqrt(d2);
        e.toLight = v / d;
        e.distance = d;
        e.irradiance = l.color / d2;
    }
    return e;
}

// E_i * max(N.L_i, 0); N unit.
inline Vec3f lightTerm(const LightEval& e, const Vec3f& n) {
    return e.irradiance * std::max(glm::dot(n, e.toLight), 0.0f);
}

// The model: `lightSum` is sum_i E_i max(N.L_i, 0) (times visibility when shadowing).
inline Vec3f shade(const Vec3f& baseColor, const Vec3f& emissive, const Vec3f& lightSum, const Vec3f& ambient) {
    return emissive + baseColor * (lightSum * kInvPi + ambient);
}

// Texel index wrapped per GL's REPEAT / CLAMP_TO_EDGE / MIRRORED_REPEAT (8.14.2).
inline int wrapTexel(int i, int n, TextureWrap w) {
    switch (w) {
        case TextureWrap::Clamp: return std::clamp(i, 0, n - 1);
        case TextureWrap::Mirror: {
            int m = i % (2 * n);
            if (m < 0) m += 2 * n;
            return m < n ? m : 2 * n - 1 - m;
        }
        default: {
            int m = i % n;
            return m < 0 ? m + n : m;
        }
    }
}

// Bilinear RGB lookup of a 4-channel linear image at (u, v). A missing image reads as white.
inline Vec3f sampleTexture(const SceneTexture& t, float u, float v) {
    if (!t.image || t.image->empty()) return Vec3f(1.0f);
    const Image& im = *t.image;
    const int w = im.width(), h = im.height();
    if (!std::isfinite(u)) u = 0.0f;
    if (!std::isfinite(v)) v = 0.0f;
    // Reduce repeat coordinates first so that huge u, v keep their fraction.
    const float x = u * float(w) - 0.5f, y = v * float(h) - 0.5f;
    const float fx0 = std::floor(x), fy0 = std::floor(y);
    const float ax = x - fx0, ay = y - fy0;
    const auto clampIdx = [](float f) { return int(std::clamp(f, -1e9f, 1e9f)); };
    const int x0 = clampIdx(fx0), y0 = clampIdx(fy0);
    const int xa = wrapTexel(x0, w, t.wrapU), xb = wrapTexel(x0 + 1, w, t.wrapU);
    const int ya = wrapTexel(y0, h, t.wrapV), yb = wrapTexel(y0 + 1, h, t.wrapV);
    const float* p00 = im.at(xa, ya);
    const float* p10 = im.at(xb, ya);
    const float* p01 = im.at(xa, yb);
    const float* p11 = im.at(xb, yb);
    Vec3f r;
    for (int k = 0; k < 3; ++k) {
        const float top = p00[k] + (p10[k] - p00[k]) * ax;
        const float bot = p01[k] + (p11[k] - p01[k]) * ax;
        r[k] = top + (bot - top) * ay;
    }
    return r;
}

// A surface point of a scene triangle at Embree-style barycentrics (b1, b2):
// p = (1 - b1 - b2) p0 + b1 p1 + b2 p2.
struct SurfacePoint {
    Vec3f position{0.0f};
    Vec3f normal{0.0f, 0.0f, 1.0f};   // interpolated shading normal (unit), on the front side
    Vec3f geometric{0.0f, 0.0f, 1.0f};  // unit geometric normal of the CCW winding
    Vec3f baseColor{1.0f};
    Vec3f emissive{0.0f};
};

inline SurfacePoint evalSurface(const Scene& s, int meshIndex, int tri, float b1, float b2) {
    const SceneMesh& m = s.meshes[std::size_t(meshIndex)];
    const std::uint32_t i0 = m.indices[3 * std::size_t(tri)], i1 = m.indices[3 * std::size_t(tri) + 1],
                        i2 = m.indices[3 * std::size_t(tri) + 2];
    const float b0 = 1.0f - b1 - b2;
    SurfacePoint sp;
    sp.position = b0 * m.positions[i0] + b1 * m.positions[i1] + b2 * m.positions[i2];
    const Vec3f g = glm::cross(m.positions[i1] - m.positions[i0], m.positions[i2] - m.positions[i0]);
    const float gl = glm::length(g);
    sp.geometric = gl > 0.0f ? g / gl : Vec3f(0.0f, 0.0f, 1.0f);
    const Vec3f n = b0 * m.normals[i0] + b1 * m.normals[i1] + b2 * m.normals[i2];
    const float nl = glm::length(n);
    sp.normal = nl > 0.0f ? n / nl : sp.geometric;
    if (m.material >= 0) {
        const SceneMaterial& mat = s.materials[std::size_t(m.material)];
        sp.baseColor = mat.baseColor;
        sp.emissive = mat.emissive;
        if (!m.uvs.empty() && (mat.baseColorTexture >= 0 || mat.emissiveTexture >= 0)) {
            const Vec2f uv = b0 * m.uvs[i0] + b1 * m.uvs[i1] + b2 * m.uvs[i2];
            if (mat.baseColorTexture >= 0)
                sp.baseColor *= sampleTexture(s.textures[std::size_t(mat.baseColorTexture)], uv.x, uv.y);
            if (mat.emissiveTexture >= 0)
                sp.emissive *= sampleTexture(s.textures[std::size_t(mat.emissiveTexture)], uv.x, uv.y);
        }
    }
    return sp;
}

// Turns the surface towards a viewer looking along `dir`: both sides of every triangle are
// seen and lit (glTF doubleSided is treated as true). Returns true if the back was seen.
inline bool faceTowards(SurfacePoint& sp, const Vec3f& dir) {
    if (glm::dot(sp.geometric, dir) > 0.0f) {
        sp.geometric = -sp.geometric;
        sp.normal = -sp.normal;
        return true;
    }
    return false;
}

// Position of sample k (0..n-1) of an n-way stratification of texel i on an `size`-texel
// axis: stratum centres, or `jitter` in [0,1) within the stratum (0.5 = centre).
inline double sampleCoord(Grid g, int i, int size, int k, int n, double jitter = 0.5) {
    const double width = g == Grid::Cell ? 1.0 / size : 1.0 / (size - 1);
    return gridCentre<double>(g, i, size) + ((k + jitter) / n - 0.5) * width;
}

// Solid angle of texel (x, y) of a size x size cube face on grid g: the exact closed form of
// envmap/mapping/solid_angle.h (the four-corner atan2 sum cancels for small texels).
inline double cubeTexelSolidAngle(Grid g, int x, int y, int size) { return cube::texelSolidAngle(g, size, x, y); }

}  // namespace envmap::baking
