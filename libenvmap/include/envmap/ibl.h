// Prefiltered image-based lighting (src/ibl/, the math in docs/ibl.md): what a real-time
// renderer reads instead of the raw map, in the split-sum form of B. Karis, "Real Shading in
// Unreal Engine 4" (SIGGRAPH 2013 course notes):
//
//   specular   a cube whose mip level l is the map convolved with the GGX (Trowbridge-Reitz)
//              lobe of roughness r_l, under n = v = r: level(r) = ∫ L(l) D(h) (n.l)+ dl /
//              ∫ D(h) (n.l)+ dl, h = (n + l) / |n + l|, the weighting of Karis 2013 and of
//              Filament's cmgen (D of B. Walter et al., "Microfacet Models for Refraction
//              through Rough Surfaces", EGSR 2007, with alpha = r^2 by default);
//   irradiance a cube of E(n) / pi = (1 / pi) ∫ L(l) (n.l)+ dl: the radiance a white
//              Lambertian surface of normal n reflects (a constant map L stays L);
//   SH         the same from the nine order-2 spherical-harmonic coefficients of the map
//              (R. Ramamoorthi and P. Hanrahan, "An Efficient Representation for Irradiance
//              Environment Maps", SIGGRAPH 2001);
//   DFG        the split-sum's scale and bias of F0 as a 2D table.
//
// The specular chain is computed two ways: exactly (a sum over every texel of the source
// cube weighted by the lobe integrated over the texel and its exact solid angle, the lobe
// culled beyond a stated share of its energy, which is reported), and fast (filtered
// importance sampling, J. Křivánek and M. Colbert, "Real-time Shading with Filtered
// Importance Sampling", EGSR 2008 / GPU Gems 3 ch. 20, reading the solid-angle-exact mip
// pyramid of the source, cubeMipPyramid in io.h). relativeRmse measures one against the other.
// The fast chain also runs on the GPU: prefilterSpecularGpu in gpu.h.
//
// Every output is a cell-grid cube (OpenGL's and Direct3D's texel grid), so the specular chain
// goes to OpenEXR, KTX2 or DDS as one mip-mapped cube (writeCubeMipChain, io.h). Work is spread over
// `threads` workers (0 = all cores) in fixed row ranges: results do not depend on the count.
#pragma once

#include "envmap/envmap.h"
#include "envmap/export.h"
#include "envmap/features.h"
#include "envmap/image.h"
#include "envmap/mapping/common.h"
#include "envmap/modes.h"

#include <array>
#include <cstdint>
#include <functional>
#include <string_view>
#include <vector>

namespace envmap {

// ---- Spherical harmonics of order 2 ------------------------------------------------------

// Nine coefficients per RGB channel, index i = l (l + 1) + m (l = 0..2, m = -l..l), of the
// real basis of Ramamoorthi and Hanrahan 2001 (eq. 3, their constants, no Condon-Shortley
// phase; the order and signs of three.js' SphericalHarmonics3) in libenvmap's frame (+Y up):
//   y0 = 0.282095                 y1 = 0.488603 y     y2 = 0.488603 z     y3 = 0.488603 x
//   y4 = 1.092548 x y             y5 = 1.092548 y z   y6 = 0.315392 (3 z^2 - 1)
//   y7 = 1.092548 x z             y8 = 0.546274 (x^2 - y^2)
// (the constants exactly: sqrt(1 / 4pi), sqrt(3 / 4pi), sqrt(15 / 4pi), sqrt(5 / 16pi),
// sqrt(15 / 16pi)).
struct ShCoefficients {
    std::array<Vec3d, 9> c{};
};

ENVMAP_API std::array<double, 9> shBasis(const Vec3d& unitDirection);

// Radiance coefficients L_lm = ∫ L(d) y_lm(d) dd of a map of any format, the map read as the
// piecewise-constant function its texels define: the sum over its texels of the texel's
// value times ∫_texel y_lm, by a 3 x 3 Gauss-Legendre rule in the texel weighted by the
// format's solid-angle density and scaled to the texel's exact solid angle
// (Mapping::texelSolidAngle; 4 pi in all). What three.js' SphericalHarmonics3 stores. The
// first three channels are R, G, B (one or two channels: grey in all three). NaN and Inf
// texels are read as 0.
ENVMAP_API ShCoefficients projectSh(const EnvMap& map, int threads = 0);
// Coefficients of an analytic environment radiance(d) (d a unit direction, libenvmap's
// frame): Gauss-Legendre in z on each hemisphere (`nodes` points each) times the rectangle
// rule of 2 `nodes` points in the azimuth. Exact to rounding where the radiance is a
// polynomial of x, y, z of degree below 2 nodes - 2 on each hemisphere z < 0, z > 0 (a
// constant, a cosine lobe max(0, z), any combination of the nine basis functions); for
// other functions the rule's error falls fast with `nodes` (2 to 4096).
ENVMAP_API ShCoefficients projectSh(const std::function<Vec3d(const Vec3d&)>& radiance, int nodes = 32);

// The coefficients in the basis with the Condon-Shortley phase (-1)^m: those of odd m
// (indices 1, 3, 5, 7) negated. Filament's cmgen uses it: its --sh-output text equals
// condonShortleyPhase(projectSh(map)) for the same map in its default (mirrored) frame, to its
// own quadrature (measured 0.1% to 2%; with --no-mirror, indices 3, 4 and 7 flip as well).
ENVMAP_API ShCoefficients condonShortleyPhase(const ShCoefficients& sh);

// Band-limiting windows against ringing (the negative lobes of a truncated expansion of a
// bright, small source), applied per band as w_l L_lm with l_max = 2:
//   none     w_l = 1
//   hann     w_l = (1 + cos(pi l / (l_max + 1))) / 2            (1, 0.75, 0.25)
//   lanczos  w_l = sin(pi l / (l_max + 1)) / (pi l / (l_max + 1)) (1, 0.827, 0.413)
// (P.-P. Sloan, "Stupid Spherical Harmonics (SH) Tricks", GDC 2008, windowing).
enum class ShWindow : std::uint8_t { None, Hann, Lanczos };
inline constexpr ModeName<ShWindow> kShWindowNames[] = {
    {"none", ShWindow::None}, {"hann", ShWindow::Hann}, {"lanczos", ShWindow::Lanczos}, {"hanning", ShWindow::Hann}};
constexpr std::span<const ModeName<ShWindow>> modeNames(ShWindow) { return kShWindowNames; }
constexpr std::string_view modeKind(ShWindow) { return "SH window"; }
ENVMAP_API std::array<double, 3> shWindowFactors(ShWindow window);
ENVMAP_API ShCoefficients windowSh(const ShCoefficients& sh, ShWindow window);

// The clamped cosine's bands (Ramamoorthi and Hanrahan 2001, eq. 8 and 9): A_0 = pi,
// A_1 = 2 pi / 3, A_2 = pi / 4, so that E(n) = sum A_l L_lm y_lm(n).
inline constexpr std::array<double, 3> kShCosineBands{kPi<double>, 2.0 * kPi<double> / 3.0, kPi<double> / 4.0};

// Coefficients pre-scaled for a Lambertian surface: c_lm = A_l L_lm / pi, so that
// sum c_lm y_lm(n) = E(n) / pi, what an irradiance cube stores (the scaling of the
// irradiance SH of Filament's cmgen, whose basis and frame differ: docs/ibl.md).
ENVMAP_API ShCoefficients shIrradianceCoefficients(const ShCoefficients& radiance);
// E(n) / pi from radiance coefficients at the unit normal n.
ENVMAP_API Vec3d shIrradiance(const ShCoefficients& radiance, const Vec3d& n);

// ---- Irradiance --------------------------------------------------------------------------

struct IrradianceOptions {
    int size = 32;        // face size of the output cube
    // The source as a cube of this face size (a power of two; the area filter, or bilinear
    // where the source is coarser), whose texels the convolution sums.
    int sourceSize = 32;
    int threads = 0;
    std::function<bool(double)> progress;  // fraction done; returning false cancels (Error(Output))
};
// The exact convolution: each output texel sums every source texel (of the cube at
// sourceSize) times ∫_texel (n.l)+ dl, exact for texels wholly above the horizon (n . the
// texel's cosine vector, J. Arvo, SIGGRAPH 1995) and by an 8 x 8 rule for those it crosses.
ENVMAP_API EnvMap irradianceCube(const EnvMap& src, const IrradianceOptions& options = {});
// E(n) / pi from SH, clamped at 0, at every texel centre of a size x size cube.
ENVMAP_API EnvMap irradianceCubeFromSh(const ShCoefficients& radiance, int size, int threads = 0);

// ---- Specular (GGX) ----------------------------------------------------------------------

enum class PrefilterMethod : std::uint8_t {
    Exact,       // the sum over the source texels, lobe culled at SpecularOptions::cutoff
    Importance,  // filtered importance sampling of the source's mip pyramid
};
inline constexpr ModeName<PrefilterMethod> kPrefilterMethodNames[] = {
    {"importance", PrefilterMethod::Importance}, {"exact", PrefilterMethod::Exact}, {"fast", PrefilterMethod::Importance}};
constexpr std::span<const ModeName<PrefilterMethod>> modeNames(PrefilterMethod) { return kPrefilterMethodNames; }
constexpr std::string_view modeKind(PrefilterMethod) { return "prefilter method"; }

struct SpecularOptions {
    int size = 128;   // face size of level 0, a power of two; level l has size >> l
    int levels = 0;   // 0: down to 4 x 4 faces (log2(size) - 1 levels), at least 1
    // Perceptual roughness of each level; empty: r_l = l / (levels - 1), linear in perceptual
    // roughness (Filament's and glTF-IBL-Sampler's choice). Each in [0, 1].
    std::vector<double> roughness;
    // alpha = r^2 (B. Burley, "Physically-Based Shading at Disney", 2012; Karis 2013), else
    // alpha = r.
    bool squareRoughness = true;
    PrefilterMethod method = PrefilterMethod::Importance;
    // Importance: GGX samples per texel (Hammersley points); more where the lobe is wide, so
    // that no sample need read a pyramid level under 8 x 8 faces (SpecularLevel::samples).
    int samples = 256;
    // Importance: when positive, the sample count of each level is chosen from this relative
    // RMSE instead of `samples`: from 32 (or the wide-lobe minimum) it doubles until the
    // level's error at `probes` texels spread over the cube, measured against the exact sum
    // there (with `cutoff`), is within the target, until doubling lowers it by less than a
    // tenth (the rest is the pyramid's reconstruction, which samples do not remove), or at
    // 65536. SpecularLevel::estimatedError and targetMet report the outcome.
    double targetError = 0;
    int probes = 128;
    // Importance: added to each sample's pyramid level 1/2 log2(Omega_s / Omega_p); Křivánek
    // and Colbert 2008 add 1 (each sample reads twice its share of the lobe: smoother, more
    // blurred).
    double lodBias = 1.0;
    // Exact: the share of the lobe's energy ∫ D(h) (n.l)+ dl beyond the cutoff cone that is
    // dropped (the cone is the smallest that keeps 1 - cutoff of it; 0 keeps the hemisphere).
    double cutoff = 1e-3;
    // The source as a cube of this face size (power of two; 0: `size`), read by both methods:
    // the exact sum visits its texels, the importance sampler its mip pyramid.
    int sourceSize = 0;
    int threads = 0;
    std::function<bool(double)> progress;  // fraction done; returning false cancels (Error(Output))
};

struct SpecularLevel {
    double roughness = 0;  // perceptual
    double alpha = 0;      // GGX's alpha
    int size = 0;          // face size
    // Exact: the angle between n and l beyond which texels are dropped (radians; pi / 2 for
    // the whole hemisphere) and the share of the lobe's energy beyond it (of the continuous
    // lobe, by quadrature of D (n.l) over the angle).
    double cutoffAngle = 0, droppedEnergy = 0;
    int samples = 0;  // Importance: the samples per texel taken (0 for a level of roughness 0)
    // Importance with a target error: the error at the probes with `samples`, and whether it
    // is within the target (-1 and true without one).
    double estimatedError = -1;
    bool targetMet = true;
    double seconds = 0;
    // Where the level was computed: Cpu, or Gpu for the levels prefilterSpecularGpu (gpu.h)
    // draws (its levels of roughness 0, the source resampled, are made on the CPU).
    Device device = Device::Cpu;
};

struct SpecularChain {
    std::vector<EnvMap> levels;  // cell-grid cubes, level l of size `size >> l`
    std::vector<SpecularLevel> info;
};

// The roughness of each level (SpecularOptions::roughness or the linear default), and
// Error(Usage) for sizes, levels, roughness values or sample counts out of range.
ENVMAP_API std::vector<double> specularRoughness(const SpecularOptions& options);
// A level of roughness 0 is the source itself resampled to the level (the area filter):
// GGX's lobe is then a mirror.
ENVMAP_API SpecularChain prefilterSpecular(const EnvMap& src, const SpecularOptions& options = {});

// sqrt(sum Omega_i |a_i - ref_i|^2 / sum Omega_i |ref_i|^2) over the texels of two maps of the
// same format, size and channels (exact solid angles Omega_i; Error(Usage) otherwise).
ENVMAP_API double relativeRmse(const EnvMap& a, const EnvMap& reference);

// ---- Sun extraction ------------------------------------------------------------------------

// A small, very bright source taken out of the map as a directional light, so that an engine
// lights it analytically (sharp shadows, no fireflies) and the prefiltered maps hold the sky.
// Around the brightest texel (Rec. 709 luminance), within the cone of `radius` degrees, every
// texel brighter than `threshold` times the sky's luminance belongs to the sun; the sky is the
// median luminance of the ring between radius and 2 radius, and the sky's colour the mean of
// the ring's texels no brighter than twice that median. The sun's texels are set to the sky's
// colour, and what they held above it is the light, so that the map plus the light keep the
// map's integral exactly:
//   irradiance  E = sum_i (L_i - sky) Omega_i, RGB: what the sun gives a surface facing it
//               (an engine's illuminance, in the map's units times sr);
//   direction   the unit vector of sum_i lum(L_i - sky) Omega_i d_i (libenvmap's frame);
//   solidAngle  sum_i Omega_i (exact texel solid angles), angularRadius its cone's half-angle
//               acos(1 - Omega / 2 pi) (the Sun: 0.27 degrees), and radiance E / Omega.
// A peak under `threshold` times the sky is no sun (found = false; the map is left as it is).
struct SunOptions {
    double radius = 5.0;      // degrees, (0, 45]
    double threshold = 20.0;  // > 1
    int threads = 0;
};
struct Sun {
    bool found = false;
    Vec3d direction{0.0}, irradiance{0.0}, radiance{0.0}, sky{0.0};
    double solidAngle = 0, angularRadius = 0;  // sr, radians
    // The brightest texel's luminance over the sky's (0 where the map is too coarse to have a
    // ring of texels between radius and 2 radius: no sun is then told from its sky).
    double peakOverSky = 0;
    double share = 0;                          // the light's share of the map's luminous integral
    int texels = 0;
};
// Finds the sun in `map` (any format and convention; a map in another convention is brought
// into libenvmap's frame first) and removes it. Error(Usage) for options out of range.
ENVMAP_API Sun extractSun(EnvMap& map, const SunOptions& options = {});
// The same sun, the map left as it is.
ENVMAP_API Sun findSun(const EnvMap& map, const SunOptions& options = {});
// Error(Usage) for options out of range (what extractSun and findSun check first).
ENVMAP_API void checkSunOptions(const SunOptions& options);

// ---- DFG table ---------------------------------------------------------------------------

// The split-sum's environment BRDF (Karis 2013) for GGX with Smith's height-correlated
// masking-shadowing (E. Heitz, "Understanding the Masking-Shadowing Function in
// Microfacet-Based BRDFs", JCGT 3(2), 2014), single scattering, Schlick's Fresnel:
//   R: A(n.v, r) = ∫ (1 - Fc) G_vis,   G: B(n.v, r) = ∫ Fc G_vis,   B: A + B
// with Fc = (1 - v.h)^5, so that the specular term is F0 A + B (Karis 2013). A + B is the
// lobe's directional albedo for F = 1, what a multiple-scattering compensation reads
// (1 + F0 (1 / (A + B) - 1): C. Kulla and A. Conty, "Revisiting Physically Based Shading at
// Imageworks", 2017; Filament's energy compensation). Column i is n.v = (i + 0.5) / size,
// row j (top first, t = 0 in OpenGL) the perceptual roughness (j + 0.5) / size, alpha as in
// SpecularOptions::squareRoughness. Integrated with `samples` Hammersley points per texel,
// importance-sampled from D.
struct DfgOptions {
    int size = 128;
    int samples = 1024;
    bool squareRoughness = true;
    int threads = 0;
};
ENVMAP_API Image dfgTable(const DfgOptions& options = {});

// The sheen table: the directional albedo of the "Charlie" sheen lobe,
//   E(n.v, r) = ∫ D(h) V(v, l) (n.l)+ dl,   D = (2 + 1/alpha) sin(theta_h)^(1/alpha) / (2 pi),
// D of A. Estevez and C. Kulla, "Production Friendly Microfacet Sheen BRDF" (Sony Imageworks,
// 2017), normalised so that ∫ D (n.h) dh = 1, and V = 1 / (4 (n.l + n.v - n.l n.v)) the
// visibility of D. Neubelt and M. Pettineo, "Crafting a Next-Gen Material Pipeline for The
// Order: 1886" (SIGGRAPH 2013), the cloth model of Filament (whose cmgen writes the same table
// as the third channel of --ibl-dfg-cloth) and the sheen albedo that scales a layer beneath it
// (KHR_materials_sheen). One channel, the axes and alpha of dfgTable. Integrated by
// importance sampling D(h) (n.h) exactly (sin theta_h = u^(1 / (2 + 1/alpha))), so that the
// estimator 4 V (n.l) (v.h) / (n.h) is bounded.
ENVMAP_API Image sheenTable(const DfgOptions& options = {});

}  // namespace envmap
