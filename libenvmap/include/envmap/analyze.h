// Sampling analysis: how well a format and size sample the sphere, texel by texel.
//
// Per texel: the exact solid angle (mapping/solid_angle.h), whether the texel lies inside,
// across or outside the domain of a disk format, and its distortion:
//   anisotropy   ratio of the singular values of the Jacobian of (texel x, y) -> direction,
//                at the texel centre and its supremum over the texel (closed forms per format:
//                cube sqrt(1 + s^2 + t^2), lat-long 1 / cos(lat) for the cell grid,
//                sphere 1 / (1 - rho^2), paraboloid 1; see solid_angle.h);
//   angular size the largest angle between two boundary points of the texel (its corners and
//                edge mid-points; for a texel the rim cuts, the corners inside, the rim
//                crossings, the mid-points of the clipped edges, points along the rim arc and
//                the texel's point nearest the disk centre).
// Per map: totals, extremes and their ratio, coefficient of variation, unused texels,
// anisotropy statistics and an effective resolution per texel budget (analyzeSampling).
//
// Every function takes a thread count (0 = all hardware threads) and returns the same bits for
// any count: work is split in fixed rows, sums are double-double, partial results are reduced
// in row order. Faces of a cube and the two paraboloid halves have identical values; square
// faces are also symmetric under mirroring and transposition, and the statistics visit one
// representative texel of each symmetry class with its multiplicity.
#pragma once

#include "envmap/envmap.h"
#include "envmap/export.h"
#include "envmap/mapping/solid_angle.h"
#include "envmap/modes.h"

#include <cstdint>
#include <vector>

namespace envmap {

// Exact solid angle (steradians) of texel (x, y) of face `face` of a map of this format, grid and
// --size. Cheap: a few transcendental calls (a 20-point rule for texels a paraboloid's rim cuts).
// Arguments are not checked: x, y must lie inside the face (see faceDims).
ENVMAP_API double texelSolidAngle(Format f, Grid g, int size, int face, int x, int y);

// Where texel (x, y) lies with respect to the domain (always Inside for cube and lat-long).
ENVMAP_API DiskCoverage texelCoverage(Format f, Grid g, int size, int x, int y);

struct TexelDistortion {
    double anisotropyCentre = 1;  // at the texel centre; +inf on a singular point; 0 outside the domain
    double anisotropyWorst = 1;   // supremum over the texel (its part inside the domain); may be +inf
    double angularSize = 0;       // radians
};
ENVMAP_API TexelDistortion texelDistortion(Format f, Grid g, int size, int face, int x, int y);

// Which per-texel quantity a sampling map holds.
enum class SamplingQuantity : std::uint8_t {
    SolidAngle,       // steradians
    Anisotropy,       // at the texel centre (0 outside the domain)
    AnisotropyWorst,  // over the texel
    AngularSize,      // radians
    Coverage,         // 1 inside, 0.5 cut by the rim, 0 outside
};
inline constexpr ModeName<SamplingQuantity> kSamplingQuantityNames[] = {
    {"solid_angle", SamplingQuantity::SolidAngle},     {"anisotropy", SamplingQuantity::Anisotropy},
    {"anisotropy_worst", SamplingQuantity::AnisotropyWorst}, {"angular_size", SamplingQuantity::AngularSize},
    {"coverage", SamplingQuantity::Coverage}};
constexpr std::span<const ModeName<SamplingQuantity>> modeNames(SamplingQuantity) { return kSamplingQuantityNames; }
constexpr std::string_view modeKind(SamplingQuantity) { return "sampling quantity"; }

// A one-channel map of the quantity, in the format's own faces (EnvMap's face order and
// orientation, so that packLayout/writeEnvMap place it in any layout).
ENVMAP_API EnvMap samplingMap(Format f, int size, Grid g, SamplingQuantity q, int threads = 0);

struct ENVMAP_API Histogram {
    double lo = 0, hi = 0;        // range of the bins (values outside are counted in the end bins)
    bool logScale = true;
    std::vector<double> counts;   // texels per bin (fractions after normalise())
    void normalise();
};

struct AnalyzeOptions {
    int threads = 0;
    int histogramBins = 0;  // 0: no histograms
    // Range of the solid-angle histogram, in units of the uniform texel solid angle 4 pi / texels,
    // and of the anisotropy histogram; both log-spaced.
    double solidAngleLo = 1e-3, solidAngleHi = 10.0;
    double anisotropyLo = 1.0, anisotropyHi = 1e3;
};

// Statistics of a map geometry. Solid angles in steradians, angles in radians. Unless a name
// says otherwise, solid-angle and anisotropy statistics are over texels wholly inside the domain.
struct SamplingStats {
    Format format = Format::Cube;
    Grid grid = Grid::Cell;
    int size = 0, faceWidth = 0, faceHeight = 0, faces = 0;
    std::int64_t texels = 0, usedTexels = 0, insideTexels = 0, partialTexels = 0;  // used = inside + partial
    double totalSolidAngle = 0;  // all texels, partial ones included (4 pi)
    double minSolidAngle = 0, maxSolidAngle = 0, meanSolidAngle = 0;
    double ratioMaxMin = 0;  // max / min
    double cv = 0;           // standard deviation / mean
    double unusedFraction = 0;
    double anisotropyMax = 1, anisotropyMedian = 1;  // at texel centres (the median is the lower median, as float)
    double anisotropyMaxInTexel = 1;                 // supremum over used texels (partial included); may be +inf
    double maxAngularSize = 0;                       // over used texels, partial included
    double maxAngularSizeInside = 0;                 // over texels wholly inside
    // Effective resolution for this texel budget. An ideal equal-area map with `texels` texels
    // has texels of solid angle 4 pi / texels, and square ones have angular diameter
    // sqrt(2 * 4 pi / texels) (idealAngularSize). A format's coarsest texel decides what it
    // resolves: effectiveTexels* is how many texels the ideal map needs to be as fine as this
    // map's coarsest texel, efficiency* = effectiveTexels* / texels.
    double idealAngularSize = 0;
    double effectiveTexelsSolidAngle = 0, efficiencySolidAngle = 0;
    double effectiveTexelsAngular = 0, efficiencyAngular = 0;
    Histogram solidAngleHistogram;  // inside texels, x = solid angle / (4 pi / texels)
    Histogram anisotropyHistogram;  // inside texels, x = anisotropy at the centre
};

// Throws Error(Usage) for a size faceDims refuses.
ENVMAP_API SamplingStats analyzeSampling(Format f, int size, Grid g, const AnalyzeOptions& options = {});

// The largest valid --size whose map has at most `texels` texels (0 if none fits).
ENVMAP_API int sizeForBudget(Format f, std::int64_t texels);
ENVMAP_API std::int64_t texelCount(Format f, int size);

}  // namespace envmap
