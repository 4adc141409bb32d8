// Private pieces of the prefiltered lighting (ibl.h): the GGX lobe, its energy, low-discrepancy
// points, and the source cube as a list of texels with exact solid angles.
#pragma once

#include "envmap/envmap.h"
#include "envmap/ibl.h"
#include "envmap/mapping/common.h"
#include "envmap/sampler.h"

#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

namespace envmap::ibl {

// GGX (Trowbridge-Reitz) normal distribution at cos(theta_h) (Walter et al. 2007, eq. 33):
// D = alpha^2 / (pi (cos^2 (alpha^2 - 1) + 1)^2), normalised so that ∫ D (n.h) dh = 1.
// The denominator is written sin^2 + cos^2 alpha^2, (1 - c)(1 + c) for the sine, which does
// not cancel where the lobe is narrow.
inline double ggxD(double alpha, double cosH) {
    const double a2 = alpha * alpha, q = (1.0 - cosH) * (1.0 + cosH) + cosH * cosH * a2;
    return a2 / (kPi<double> * q * q);
}

// The split-sum lobe (n = v) per unit solid angle of l at c = n.l: D(h) (n.l)+, with
// (n.h)^2 = (1 + c) / 2 for h the half vector of n and l.
inline double lobeWeight(double alpha, double c) {
    if (c <= 0.0) return 0.0;
    const double a2 = alpha * alpha, q = 0.5 * (1.0 - c) + 0.5 * (1.0 + c) * a2;
    return a2 / (kPi<double> * q * q) * c;
}

// ∫ D(h) (n.l)+ dl over the cone of half-angle theta (radians) about n, by Gauss-Legendre
// on intervals of theta_h graded geometrically from alpha / 64 (the lobe's scale) up.
double lobeEnergy(double alpha, double theta);
// The smallest cone angle beyond which the lobe keeps at most `share` of its energy
// (pi / 2 where that is the whole hemisphere, or share <= 0).
double lobeCutoffAngle(double alpha, double share);

// Nodes and weights of n-point Gauss-Legendre quadrature on [-1, 1], nodes ascending.
std::vector<std::pair<double, double>> gaussLegendre(int n);

// GGX's alpha of a perceptual roughness.
inline double alphaOf(double roughness, bool squared) { return squared ? roughness * roughness : roughness; }

// Hammersley point i of n: (i / n, the base-2 radical inverse of i).
inline double radicalInverse2(std::uint32_t i) {
    i = (i << 16u) | (i >> 16u);
    i = ((i & 0x55555555u) << 1u) | ((i & 0xAAAAAAAAu) >> 1u);
    i = ((i & 0x33333333u) << 2u) | ((i & 0xCCCCCCCCu) >> 2u);
    i = ((i & 0x0F0F0F0Fu) << 4u) | ((i & 0xF0F0F0F0u) >> 4u);
    i = ((i & 0x00FF00FFu) << 8u) | ((i & 0xFF00FF00u) >> 8u);
    return double(i) * 2.3283064365386963e-10;
}

// The GGX half vector (tangent space, z = n) of the point (u1, u2) of the unit square,
// distributed as D(h) (n.h) (Walter et al. 2007, eq. 35-36).
inline Vec3d sampleGgxHalf(double alpha, double u1, double u2) {
    const double a2 = alpha * alpha;
    const double cos2 = (1.0 - u1) / (1.0 + (a2 - 1.0) * u1);
    const double c = std::sqrt(std::max(0.0, cos2)), s = std::sqrt(std::max(0.0, 1.0 - cos2));
    const double phi = 2.0 * kPi<double> * u2;
    return {s * std::cos(phi), s * std::sin(phi), c};
}

// A tangent frame (t, b, n) continuous everywhere but at +-Y: t = normalize(Y x n).
struct Frame {
    Vec3d t, b, n;
};
inline Frame frameAbout(const Vec3d& n) {
    Vec3d t{n.z, 0.0, -n.x};  // Y x n
    const double len = std::sqrt(t.x * t.x + t.z * t.z);
    t = len > 1e-12 ? t / len : Vec3d{1.0, 0.0, 0.0};
    return {t, glm::cross(n, t), n};
}

// Filtered importance sampling's pieces shared by the CPU (specular.cpp) and the GPU
// (specular_gl.cpp) chains, so that both take the same samples and read the same levels.
//
// One sample of the pattern: l in tangent space (z = n), its weight n.l and its pyramid level
// before the direction's own term: 1/2 log2(Omega_s / Omega_p,centre) + bias.
struct LobeSample {
    Vec3d l;
    double weight, lod;
};
// The coarsest pyramid level read (faces of at least 8 texels), of a pyramid of `levels`
// levels over a source of faces `sourceSize`.
double coarsestLod(std::size_t levels, int sourceSize);
// The samples a level of GGX alpha takes (SpecularLevel::samples): `samples`, or more where
// the lobe is wide (specular.cpp).
int lobeSampleCount(double alpha, int samples, double lodBias, int sourceSize, double maxLod);
// The `samples` Hammersley points of the lobe, those with l below the horizon left out.
std::vector<LobeSample> lobeSamples(double alpha, int samples, double lodBias, int sourceSize);

// The texels of a cell-grid cube as a flat list (face-major, rows top first): centre
// direction, exact solid angle and RGB, with 8 x 8 tiles per face (or one texel per tile
// for faces under 8 texels) bounded by a cone, so that a convolution skips whole tiles
// outside its lobe.
struct SourceTexels {
    int size = 0;       // face size
    int tile = 1;       // texels per tile side
    int tilesPerSide = 0;
    std::vector<Vec3d> dir;
    std::vector<double> omega;
    std::vector<Vec3d> rgb;
    // ∫_texel l dl, exactly: half the sum over the texel's geodesic edges of the angle of
    // the edge times the unit normal of its plane (J. Arvo, "Applications of Irradiance
    // Tensors to the Simulation of Non-Lambertian Phenomena", SIGGRAPH 1995, after Lambert),
    // so that ∫_texel (n.l) dl = n . cosineVector for a texel wholly above n's horizon.
    std::vector<Vec3d> cosineVector;
    // sin of the largest angle from the texel's centre to a corner: the texel is wholly above
    // n's horizon where n.dir >= sinRadius, wholly below where n.dir <= -sinRadius.
    std::vector<double> sinRadius;
    std::vector<Vec3d> tileAxis;     // unit direction of the tile's centre
    std::vector<double> tileRadius;  // the largest angle from the axis to a corner (radians)
    // Index of texel (face, x, y).
    std::size_t index(int f, int x, int y) const {
        return (std::size_t(f) * std::size_t(size) + std::size_t(y)) * std::size_t(size) + std::size_t(x);
    }
};
SourceTexels sourceTexels(const EnvMap& cube);

// The samples of a fast level (`info`: its alpha and face size given) on either device:
// SpecularLevel::samples from lobeSampleCount of SpecularOptions::samples, or with
// SpecularOptions::targetError the count chosen against the exact sum at probe texels (from 32
// samples or the wide-lobe minimum, doubled until the error of filtered importance sampling
// there is within the target, stops falling by a tenth per doubling, or reaches 65536), with
// estimatedError and targetMet. The probes read `pyramid` through `samplers` as the CPU chain
// does and the exact sum reads `texels`; both are made on first use when empty.
void fastLevelSamples(SpecularLevel& info, const SpecularOptions& options, const EnvMap& source,
                      const std::vector<EnvMap>& pyramid, std::vector<std::unique_ptr<EnvSampler>>& samplers,
                      SourceTexels& texels);

// The map as a cell-grid cube of RGB at face size `size`: the area filter where the map is
// at least as fine as the cube, bilinear where it is coarser (NaN/Inf read as 0); one or two
// channels give grey in all three.
EnvMap rgbCube(const EnvMap& src, int size, int threads);

// Calls fn(face, x, y, direction, out) for every texel of a size x size cell-grid cube,
// rows spread over `threads` workers.
void forEachCubeTexel(EnvMap& out, int threads, const std::function<void(int, int, int, const Vec3d&, float*)>& fn);

}  // namespace envmap::ibl
