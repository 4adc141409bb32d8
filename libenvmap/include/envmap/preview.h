// Preview: a reflective object lit by an environment map of any format, drawn in front of
// that environment as a skybox, by two renderers that compute the same picture:
//   Gpu  OpenGL 4.5 (src/preview/gl.cpp, shaders/preview/): the lookup goes through the
//        format's own mapping in the shader.
//   Cpu  the reference (src/preview/): rays against the analytic objects (Embree for meshes),
//        the same camera, material, EnvSampler lookup and tone curve.
// The camera, objects, uv, materials (mirror, Schlick's Fresnel, a glossy chain prefiltered
// with Filter::Area, matcap, a GGX split-sum chain), ripple and blend are defined in
// docs/preview.md.
// Output: linear RGB (float, 3 channels), before exposure. toneMap() applies exposure and the
// tone curve for 8-bit outputs; EXR outputs get the exposure only.
#pragma once

#include "envmap/export.h"
#include "envmap/modes.h"
#include "envmap/envmap.h"
#include "envmap/ibl.h"
#include "envmap/image.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace envmap {

enum class PreviewObject : std::uint8_t { Sphere, Torus, Teapot, Mesh };
enum class PreviewMaterial : std::uint8_t { Mirror, Fresnel, Glossy, Matcap, Ggx };
// What the Ggx material multiplies the prefiltered radiance by (the second factor of the split
// sum, B. Karis, "Real Shading in Unreal Engine 4", SIGGRAPH 2013):
//   None      1: the chain's value itself (a constant environment stays that constant)
//   SplitSum  F0 A(n.v, r) + B(n.v, r) from dfgTable (ibl.h), F0 = PreviewOptions::specularF0
enum class PreviewBrdf : std::uint8_t { None, SplitSum };
enum class PreviewDevice : std::uint8_t { Gpu, Cpu };
// Tone curves for display outputs (after exposure, before the sRGB encode):
//   Clamp     none: values are clipped to [0, 1] by the 8-bit encode
//   Reinhard  x / (1 + x) per channel (Reinhard et al. 2002, eq. 3)
//   Aces      Narkowicz's fit of the ACES RRT+ODT, (x (2.51 x + 0.03)) / (x (2.43 x + 0.59) + 0.14),
//             clamped to [0, 1] (K. Narkowicz, "ACES Filmic Tone Mapping Curve", 2015)
enum class ToneCurve : std::uint8_t { Clamp, Reinhard, Aces };

inline constexpr ModeName<PreviewObject> kPreviewObjectNames[] = {
    {"sphere", PreviewObject::Sphere}, {"torus", PreviewObject::Torus}, {"teapot", PreviewObject::Teapot}, {"mesh", PreviewObject::Mesh}};
constexpr std::span<const ModeName<PreviewObject>> modeNames(PreviewObject) { return kPreviewObjectNames; }
constexpr std::string_view modeKind(PreviewObject) { return "object"; }
inline constexpr ModeName<PreviewMaterial> kPreviewMaterialNames[] = {{"mirror", PreviewMaterial::Mirror},
                                                                      {"fresnel", PreviewMaterial::Fresnel},
                                                                      {"glossy", PreviewMaterial::Glossy},
                                                                      {"matcap", PreviewMaterial::Matcap},
                                                                      {"ggx", PreviewMaterial::Ggx}};
constexpr std::span<const ModeName<PreviewMaterial>> modeNames(PreviewMaterial) { return kPreviewMaterialNames; }
constexpr std::string_view modeKind(PreviewMaterial) { return "material"; }
inline constexpr ModeName<PreviewBrdf> kPreviewBrdfNames[] = {
    {"none", PreviewBrdf::None}, {"dfg", PreviewBrdf::SplitSum}, {"split-sum", PreviewBrdf::SplitSum}};
constexpr std::span<const ModeName<PreviewBrdf>> modeNames(PreviewBrdf) { return kPreviewBrdfNames; }
constexpr std::string_view modeKind(PreviewBrdf) { return "BRDF"; }
inline constexpr ModeName<PreviewDevice> kPreviewDeviceNames[] = {{"gpu", PreviewDevice::Gpu}, {"cpu", PreviewDevice::Cpu}};
constexpr std::span<const ModeName<PreviewDevice>> modeNames(PreviewDevice) { return kPreviewDeviceNames; }
constexpr std::string_view modeKind(PreviewDevice) { return "device"; }
inline constexpr ModeName<ToneCurve> kToneCurveNames[] = {
    {"clamp", ToneCurve::Clamp}, {"reinhard", ToneCurve::Reinhard}, {"aces", ToneCurve::Aces}, {"none", ToneCurve::Clamp}};
constexpr std::span<const ModeName<ToneCurve>> modeNames(ToneCurve) { return kToneCurveNames; }
constexpr std::string_view modeKind(ToneCurve) { return "tone curve"; }

inline std::string_view toString(PreviewObject o) { return modeName(o); }
inline std::string_view toString(PreviewMaterial m) { return modeName(m); }
inline std::string_view toString(PreviewBrdf b) { return modeName(b); }
inline std::string_view toString(PreviewDevice d) { return modeName(d); }
inline std::string_view toString(ToneCurve t) { return modeName(t); }
// "mesh" is not parsed: a mesh object is given by its file.
inline std::optional<PreviewObject> parsePreviewObject(std::string_view s) {
    const auto o = parseMode<PreviewObject>(s);
    return o == PreviewObject::Mesh ? std::nullopt : o;
}
inline std::optional<PreviewMaterial> parsePreviewMaterial(std::string_view s) { return parseMode<PreviewMaterial>(s); }
inline std::optional<PreviewBrdf> parsePreviewBrdf(std::string_view s) { return parseMode<PreviewBrdf>(s); }
inline std::optional<PreviewDevice> parsePreviewDevice(std::string_view s) { return parseMode<PreviewDevice>(s); }
inline std::optional<ToneCurve> parseToneCurve(std::string_view s) { return parseMode<ToneCurve>(s); }

struct PreviewCamera {
    double yaw = 0.0, pitch = 15.0;  // degrees
    double distance = 3.0;           // from the origin; must exceed the object's radius 1
    double fov = 45.0;               // vertical, degrees, in (0, 170)
};

struct PreviewRipple {
    double amplitude = 0.0, frequency = 0.0, speed = 0.0;  // amplitude in thousandths of a radian
    bool enabled() const { return amplitude != 0.0; }
};

struct PreviewOptions {
    int width = 512, height = 512;
    PreviewCamera camera;
    PreviewObject object = PreviewObject::Sphere;
    std::string meshPath;                         // for PreviewObject::Mesh
    PreviewMaterial material = PreviewMaterial::Mirror;
    Vec3d baseColor{0.04};                        // Fresnel F0 (linear RGB)
    double roughness = 0.3;                       // Glossy and Ggx, perceptual, in [0, 1]
    // Ggx: the prefiltered GGX chain read at `roughness`: levels[l] cell-grid cubes of faces
    // levels[0]'s >> l, info[l].roughness their perceptual roughness, increasing (a chain of
    // prefilterSpecular, or one read from a file with its roughness stated). The lookup blends
    // linearly between the two levels whose roughness brackets `roughness` (clamped to the
    // first and last), each read bilinearly with seamless cube edges. Null: the chain is
    // computed from the map by prefilterSpecular (importance sampling, 256 samples, alpha =
    // r^2, levels down to 4 x 4 faces, r_l = l / (L - 1)) at `specularSize`.
    std::shared_ptr<const SpecularChain> specular;
    int specularSize = 0;                         // 0: the map's cube-equivalent face size as a power of two, in [8, 128]
    PreviewBrdf brdf = PreviewBrdf::None;         // Ggx
    Vec3d specularF0{1.0};                        // Ggx with SplitSum: F0 (default 1, a white metal)
    std::shared_ptr<const Image> mask;            // discard where channel 0 < 0.5
    std::shared_ptr<const Image> displacement;    // channel 0 x displaceAmount along the normal
    double displaceAmount = 0.1;
    PreviewRipple ripple;
    bool skybox = true;                           // false: black behind the object
    int threads = 0;                              // CPU renderer and preparation (0: all cores)
};

// What changes from frame to frame.
struct PreviewFrame {
    double yawOffset = 0.0;  // degrees added to the camera's yaw (turntable)
    double time = 0.0;       // seconds (ripple phase)
    double blend = 0.0;      // weight of the second environment, [0, 1]
};

// Frame `index` of `frames`: yawOffset = 360 index / frames when `turntable`, time = index / 24
// (24 frames per second), blend = (1 - cos(pi index / (frames - 1))) / 2 (a sine mix
// over half a period: the first map at the first frame, the second at the last; 1/2 for one frame).
ENVMAP_API PreviewFrame previewFrame(int index, int frames, bool turntable);

struct PreviewInfo {
    PreviewDevice device = PreviewDevice::Cpu;
    std::string renderer;           // "cpu (N threads)", or the GL renderer string
    Format format = Format::Cube;   // format of the map as looked up (matcap: sphere)
    int envSize = 0;
    int glossyLevels = 1;           // levels of the prefiltered chain (1 unless glossy or ggx)
    std::vector<double> levelRoughness;  // ggx: the chain's roughness per level
    double lod = 0;                 // glossy and ggx: the fractional level read
    bool analytic = false;          // the object is intersected analytically (sphere/torus, no displacement)
    std::size_t triangles = 0;      // triangles drawn or traced (the GPU's proxy for analytic objects)
    std::vector<std::string> notes; // conversions made (blend map, matcap, node grid)
    // GPU: the #defines of each program used (skybox, object), in that order.
    std::vector<std::vector<std::pair<std::string, std::string>>> variants;
    double prepareSeconds = 0.0;    // mip chain, geometry, uploads, shader compiles
    double compileSeconds = 0.0;
};

// Prepares everything that does not change between frames (conversions, the prefiltered
// chain, geometry, GPU textures and programs), then renders frames. Throws Error(Usage) for
// invalid options, Error(Input) for unreadable meshes, Error(Unsupported) when the device or
// (CPU meshes, displacement) Embree is not available.
class ENVMAP_API PreviewRenderer {
public:
    PreviewRenderer(const EnvMap& env, const PreviewOptions& options, PreviewDevice device,
                    const EnvMap* blend = nullptr);
    ~PreviewRenderer();
    PreviewRenderer(const PreviewRenderer&) = delete;
    PreviewRenderer& operator=(const PreviewRenderer&) = delete;

    // Linear RGB, width x height, row 0 at the top. `seconds` receives the frame's render time
    // (GPU: draw and read-back, to completion).
    Image render(const PreviewFrame& frame = {}, double* seconds = nullptr);
    const PreviewInfo& info() const;

    class Impl;

private:
    std::unique_ptr<Impl> impl_;
};

// One frame.
ENVMAP_API Image renderPreview(const EnvMap& env, const PreviewOptions& options, PreviewDevice device,
                    const EnvMap* blend = nullptr, const PreviewFrame& frame = {});

// In place: multiply by 2^exposure, then the tone curve. Alpha (a 4th channel) is left alone.
ENVMAP_API void toneMap(Image& image, double exposure, ToneCurve curve);
ENVMAP_API float toneCurve(float x, ToneCurve curve);

// --compare: the object lit through cube, lat-long, sphere and dual-paraboloid versions of one
// environment at the same texel budget (convert(..., Filter::Area) to sizeForBudget), each
// beside a reference and over its difference image.
struct CompareOptions {
    PreviewOptions preview;               // camera, object, material, size of each cell
    PreviewDevice device = PreviewDevice::Cpu;  // renders of the four versions
    std::int64_t texelBudget = 0;         // 0: texelCount(cube, 128)
    double exposure = 0.0;
    ToneCurve tone = ToneCurve::Aces;
    double diffScale = 8.0;               // difference images show |render - reference| x diffScale (after exposure)
};

struct CompareEntry {
    Format format = Format::Cube;
    int size = 0;
    std::int64_t texels = 0;
    double rmse = 0.0, maxError = 0.0;  // linear, over all pixels and channels, before exposure
    double renderSeconds = 0.0;
};

struct CompareResult {
    Image sheet;                     // linear RGB, ready for an sRGB encode (tone curve applied)
    std::vector<CompareEntry> entries;
    std::string font;                // TTF used for the labels, "" if none (no labels)
    double referenceSeconds = 0.0;
};

// The reference is a CPU render of `env` itself (at its full resolution, bilinear).
ENVMAP_API CompareResult previewCompare(const EnvMap& env, const CompareOptions& options);

}  // namespace envmap
