// Baking a cube map at a point of a scene (docs/baking.md).
//
// Both methods compute the same thing for every sample direction d of a cube texel:
// the radiance that the shading model (bake/shading.h, mirrored in shaders/bake/shading.glsl)
// gives the nearest surface along d beyond the near plane, or the background along d:
//
//     L = emissive + baseColour x ( sum_lights E_i max(N.L_i, 0) / pi  +  ambient )
//
//   E_i      directional: the light's illuminance (lux); point: intensity / d^2 (candela / m^2)
//   ambient  the background's mean radiance over the sphere (solid-angle weighted), 0 without one
//   N        the interpolated shading normal, turned to the side the sample sees (two-sided)
//
// That is a Lambertian surface (BRDF baseColour / pi) under the punctual lights, plus the
// exact Lambertian response to a constant environment of the background's mean radiance.
// No shadows or interreflection by default; the Embree baker can trace shadow rays to the
// lights (`shadows`), which the raster baker does not do.
//
// Samples: spp = n x n samples per texel at the centres of an n x n grid of equal strata of
// the texel's (u, v) square (Embree may jitter within them). The sample direction of (u, v) is
// exactly cube::toDirection(face, u, v); the raster baker's cameras put their pixel centres
// on the same points, so both bakers see the same directions. Output: a cube EnvMap in GL
// orientation with 3 channels (RGB).
#pragma once

#include "envmap/export.h"
#include "envmap/modes.h"
#include "envmap/envmap.h"
#include "envmap/scene.h"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace envmap {

enum class BakeMethod : std::uint8_t { Raster, Embree };
inline constexpr ModeName<BakeMethod> kBakeMethodNames[] = {
    {"embree", BakeMethod::Embree}, {"raster", BakeMethod::Raster}, {"gpu", BakeMethod::Raster}, {"cpu", BakeMethod::Embree}};
constexpr std::span<const ModeName<BakeMethod>> modeNames(BakeMethod) { return kBakeMethodNames; }
constexpr std::string_view modeKind(BakeMethod) { return "bake method"; }
inline std::string_view toString(BakeMethod m) { return modeName(m); }
inline std::optional<BakeMethod> parseBakeMethod(std::string_view s) { return parseMode<BakeMethod>(s); }

struct BakeOptions {
    BakeMethod method = BakeMethod::Embree;
    Vec3d position{0.0};      // the probe
    int size = 256;           // cube face edge in texels
    int spp = 1;              // samples per texel: a square number (1, 4, 9, 16, ...)
    Grid grid = Grid::Cell;   // Node: texel centres on the face edges (OpenEXR cubes)
    double nearPlane = 1e-3;  // surfaces closer than this plane (distance along the face axis) are not seen
    bool shadows = false;     // Embree only: shadow rays to the lights
    bool jitter = false;      // Embree only: a deterministic random offset within each stratum
    std::uint32_t seed = 0;   // jitter seed
    int threads = 0;          // Embree: worker threads (0: all); the output does not depend on it
    std::function<bool(double)> progress;  // fraction done; return false to cancel
};

struct BakeReport {
    std::string method;                 // "embree" / "raster"
    std::string device;                 // "cpu (embree 3.x, N threads)" or the GL renderer
    std::vector<std::string> warnings;
    int spp = 1;
    Vec3f ambient{0.0f};                // the ambient term used
    std::int64_t primaryRays = 0;       // Embree: rays from the probe
    std::int64_t shadowRays = 0;        // Embree: shadow rays
    std::int64_t samples = 0;           // samples taken (size^2 x 6 x spp)
    std::int64_t backfaceSamples = 0;   // samples whose nearest surface was seen from behind
    std::int64_t missSamples = 0;       // samples that saw the background
    double setupSeconds = 0.0;          // BVH build / context, shader and upload
    double renderSeconds = 0.0;         // tracing / drawing and read-back
    double mraysPerSecond = 0.0;        // Embree: (primary + shadow) / renderSeconds / 1e6
    double framesPerSecond = 0.0;       // raster: cube faces drawn per second / 6
};

// Whether this build and machine can bake with `m`; if not, `why` says why.
ENVMAP_API bool bakeAvailable(BakeMethod m, std::string* why = nullptr);

// Bakes the cube map. Throws Error(Usage) for invalid options (size, spp, an option the
// method lacks), Error(Unsupported) when the method is not built or cannot run here, and
// Error(Output) "cancelled" when progress returns false. Findings that leave a defined
// result (a probe that sees mostly back faces, i.e. is probably inside geometry) are warnings.
ENVMAP_API EnvMap bake(const Scene& scene, const BakeOptions& options, BakeReport* report = nullptr);

// Many probes of one scene with one setup: the constructor checks the options as bake() does
// (options.position is not used) and, for the Embree method, builds the BVH and the
// background's sampler once; each bake(position) then traces one probe and gives the map
// bake() would give for those options at that position. The raster method shares the GL
// context between probes but uploads the scene for each. Not thread-safe: one bake at a time.
class ENVMAP_API ProbeBaker {
public:
    ProbeBaker(const Scene& scene, const BakeOptions& options);
    ~ProbeBaker();
    ProbeBaker(const ProbeBaker&) = delete;
    ProbeBaker& operator=(const ProbeBaker&) = delete;

    // The report's setupSeconds is the setup this probe paid on its own: 0 for Embree (see
    // setupSeconds()), the uploads for raster.
    EnvMap bake(const Vec3d& position, BakeReport* report = nullptr);
    // Seconds the constructor spent on the shared setup (the BVH build).
    double setupSeconds() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace envmap
