// What the two preview renderers share: the camera, the objects' geometry and uv, the
// prefiltered environment chain, the lookups written once in double (the GLSL in
// shaders/preview/ mirrors them), and the interfaces of the device back-ends.
#pragma once

#include <algorithm>
#include "envmap/preview.h"
#include "envmap/sampler.h"
#include "shared_constants.h"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace envmap::preview {

inline constexpr double kTorusMajor = shared::TORUS_MAJOR, kTorusMinor = shared::TORUS_MINOR;

// --- camera -------------------------------------------------------------------------------
struct Camera {
    Vec3d eye, forward, right, up;  // world frame; forward towards the origin
    double tanHalfFov = 0, aspect = 1;
    int width = 0, height = 0;
    // Unit direction of the ray through the centre of pixel (x, y), row 0 at the top.
    Vec3d ray(int x, int y) const {
        const double sx = (2.0 * (x + 0.5) / width - 1.0) * tanHalfFov * aspect;
        const double sy = (1.0 - 2.0 * (y + 0.5) / height) * tanHalfFov;
        return glm::normalize(forward + sx * right + sy * up);
    }
    // World -> eye frame (rows right, up, -forward): the eye looks down -Z.
    Vec3d toEye(const Vec3d& d) const { return {glm::dot(d, right), glm::dot(d, up), -glm::dot(d, forward)}; }
};
Camera makeCamera(const PreviewOptions& o, const PreviewFrame& f);
void validate(const PreviewOptions& o);

// --- geometry -----------------------------------------------------------------------------
// Interleaved per-vertex data shared by the GPU (vertex buffer) and the CPU (Embree mesh).
struct Mesh {
    std::vector<Vec3f> positions, normals;
    std::vector<Vec2f> uvs;
    std::vector<Vec3f> du, dv;  // dP/du, dP/dv (zero where unknown): for the displaced normal
    std::vector<std::uint32_t> indices;
    std::size_t triangles() const { return indices.size() / 3; }
};
Mesh makeSphereMesh(int segments, int rings, double radius);
Mesh makeTorusMesh(int segments, int sides, double major, double minor);
Mesh makeTeapotMesh(int resolution);
// A mesh file, centred on its bounding box and scaled to a bounding sphere of radius 1.
Mesh loadMeshFile(const std::string& path);
// Per-vertex dP/du, dP/dv from the triangles' uvs (Lengyel's method), for meshes from files.
void computeUvTangents(Mesh& m);
// Displaces every vertex along its normal by amount x h(uv) and recomputes its normal from
// the displaced tangents (the vertex shader does the same): h = channel 0, bilinear, repeat;
// dh/du, dh/dv by central differences of one texel.
//   P' = P + a h N,  N' = normalize((P_u + a h_u N) x (P_v + a h_v N)), turned to N's side.
Mesh displaceMesh(const Mesh& m, const Image& height, double amount);

// Bilinear lookup of channel 0 with repeat wrap, texel centres at (i + 1/2) / n.
double sampleRepeat(const Image& img, double u, double v);

// uv of the analytic objects at an object-space point.
Vec2d sphereUv(const Vec3d& n);
Vec2d torusUv(const Vec3d& p);
Vec3d torusNormal(const Vec3d& p);
double torusDistance(const Vec3d& p);  // exact signed distance

// --- environment --------------------------------------------------------------------------
// One environment as both renderers see it: the prefiltered chain (level 0 the map itself on
// the cell grid) and a sampler per level.
struct EnvChain {
    std::vector<EnvMap> levels;
    std::vector<std::unique_ptr<EnvSampler>> samplers;
    double texelAngle = 0;  // radians, at level 0's face centre
    int channels() const { return levels.front().channels(); }
    // RGB at direction d and fractional level lod (linear between integer levels).
    Vec3d lookup(const Vec3d& d, double lod) const;
};
void buildChain(EnvChain& chain, const EnvMap& map, int levels, int threads);
// Number of glossy levels for a format and size: halvings down to a 2-texel cube face or a
// 4-texel width of the other formats (lat-long widths stay even), at most PREVIEW_MAX_LEVELS.
int chainLevels(Format f, int size);
double nominalTexelAngle(Format f, int size);
double lodForRoughness(double roughness, double texelAngle, int levels);
// The Ggx material's level: l0 + (r - r_l0) / (r_l1 - r_l0) between the two levels whose
// roughness brackets r (`levelRoughness` increasing), clamped to the first and the last.
double lodForLevelRoughness(const std::vector<double>& levelRoughness, double roughness);
// The Ggx chain as the renderers read it: `chain`'s levels on the cell grid in libenvmap's
// frame (bilinear conversion otherwise). Error(Usage) unless they are cubes of halving faces
// with increasing roughness in [0, 1], one per level, at most PREVIEW_MAX_LEVELS.
void buildSpecularChain(EnvChain& env, const SpecularChain& chain, int threads);
// Bilinear lookup of channels 0 and 1 (A, B) of the DFG table (dfgTable, ibl.h) at
// x = n.v, y = perceptual roughness, texel centres at (i + 1/2) / size, clamped to the edge
// texels (the GLSL in object.frag mirrors it with float weights).
inline Vec2d dfgLookup(const Image& t, double nv, double roughness) {
    const int w = t.width(), h = t.height();
    const double x = std::clamp(nv, 0.0, 1.0) * w - 0.5, y = std::clamp(roughness, 0.0, 1.0) * h - 0.5;
    const double fx0 = std::floor(x), fy0 = std::floor(y), fx = x - fx0, fy = y - fy0;
    const int x0 = std::clamp(int(fx0), 0, w - 1), x1 = std::clamp(int(fx0) + 1, 0, w - 1);
    const int y0 = std::clamp(int(fy0), 0, h - 1), y1 = std::clamp(int(fy0) + 1, 0, h - 1);
    auto at = [&](int i, int j) { return Vec2d(t.at(i, j)[0], t.at(i, j)[1]); };
    return (1.0 - fy) * ((1.0 - fx) * at(x0, y0) + fx * at(x1, y0)) + fy * ((1.0 - fx) * at(x0, y1) + fx * at(x1, y1));
}

// Reflection, Fresnel, ripple: the shading shared by both renderers.
inline Vec3d reflectDir(const Vec3d& d, const Vec3d& n) { return d - 2.0 * glm::dot(d, n) * n; }
inline Vec3d schlick(const Vec3d& f0, double cosTheta) {
    const double m = std::pow(std::clamp(1.0 - cosTheta, 0.0, 1.0), 5.0);
    return f0 + (Vec3d(1.0) - f0) * m;
}
// Duff et al. 2017, listing 3.
inline void orthonormalBasis(const Vec3d& n, Vec3d& b1, Vec3d& b2) {
    const double sign = n.z >= 0.0 ? 1.0 : -1.0;  // (GLSL has no copysign)
    const double a = -1.0 / (sign + n.z), b = n.x * n.y * a;
    b1 = {1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x};
    b2 = {b, sign + n.y * n.y * a, -n.y};
}
inline Vec3d ripple(const Vec3d& r, const Vec2d& uv, const PreviewRipple& rp, double time, double scale) {
    if (!rp.enabled() || scale == 0.0) return r;
    const double phase = rp.frequency * glm::length(uv - Vec2d(0.5)) + rp.speed * time;
    Vec3d e1, e2;
    orthonormalBasis(r, e1, e2);
    return glm::normalize(r + (rp.amplitude / 1000.0) * scale * (std::sin(phase) * e1 + std::cos(phase) * e2));
}

// --- the prepared scene and the back-ends ---------------------------------------------------
enum class Analytic : int { None = 0, Sphere = 1, Torus = 2 };

struct Scene {
    PreviewOptions options;
    EnvChain env, env2;  // env2 empty unless blending
    bool blend = false;
    Format format = Format::Cube;
    Analytic analytic = Analytic::None;
    Mesh mesh;     // the object (None), or the GPU's proxy (Sphere, Torus); displaced already for the CPU
    Mesh gpuMesh;  // what the GPU draws: undisplaced (its vertex shader displaces) or the proxy
    double lod = 0;  // glossy level, or the ggx chain's
    EnvChain spec;   // ggx: the GGX chain (cubes), empty otherwise
    Image dfg;       // ggx with PreviewBrdf::SplitSum: the DFG table (A, B, A + B)
    PreviewInfo info;
};

class FrameRenderer {
public:
    virtual ~FrameRenderer() = default;
    virtual Image render(const PreviewFrame& frame, double* seconds) = 0;
};

std::unique_ptr<FrameRenderer> makeCpuRenderer(const Scene& scene);
// Throws Error(Unsupported) when GL is not built or no context can be made.
std::unique_ptr<FrameRenderer> makeGpuRenderer(Scene& scene);

// Ray queries against a triangle mesh (Embree). `tnear` excludes earlier hits.
struct MeshHit {
    double t = 0;
    unsigned triangle = 0;
    double b1 = 0, b2 = 0;  // barycentrics of vertices 1 and 2
};
class MeshTracer {
public:
    virtual ~MeshTracer() = default;
    virtual bool intersect(const Vec3d& origin, const Vec3d& dir, double tnear, MeshHit& hit) const = 0;
};
// Throws Error(Unsupported) when Embree is not built in.
std::unique_ptr<MeshTracer> makeMeshTracer(const Mesh& mesh);
bool meshTracerAvailable();

}  // namespace envmap::preview
