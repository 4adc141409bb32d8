// Scenes for baking (and meshes for the preview): triangles in world space with the few
// material and light terms the shading model of docs/baking.md uses.
//
// Loaded from glTF 2.0 (.gltf / .glb) or Wavefront OBJ + MTL (.obj). What is read:
//   geometry   triangle meshes (glTF TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN; OBJ polygons,
//              quads included, triangulated), flattened through the node hierarchy
//   normals    from the file, else computed: flat for glTF (as its spec requires), smooth
//              within an OBJ smoothing group (`s N`), flat for `s off`
//   material   base colour factor x texture (glTF baseColor, MTL Kd / map_Kd) and emission
//              factor x texture (glTF emissive x KHR_materials_emissive_strength, MTL Ke / map_Ke);
//              glTF textures decode as sRGB (8-bit) through readImage, like every file here
//   lights     glTF KHR_lights_punctual directional and point lights (spot lights are
//              reported and skipped), plus lights the caller adds
//   background an environment map rays that hit nothing see: SceneOptions::background, or the
//              glTF scene's extras {"background": "file"} (relative to the .gltf)
//   nodes      named points for --probe: glTF node world origins, OBJ object/group bbox centres
//
// Geometry is cleaned, never silently: triangles with a non-finite vertex or zero area are
// dropped and counted in SceneReport; a texture that cannot be read becomes white (the
// factor alone) with a warning. Structural damage (malformed file, index out of range,
// accessor past its buffer) is Error(Input) naming the file and the element.
#pragma once

#include "envmap/envmap.h"
#include "envmap/export.h"
#include "envmap/io.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace envmap {

using Vec2f = Vec2<float>;

enum class TextureWrap : std::uint8_t { Repeat, Clamp, Mirror };

struct SceneTexture {
    std::string source;                  // file it came from ("FILE#image N" when embedded)
    std::shared_ptr<const Image> image;  // linear RGBA (4 channels); null if it could not be read
    TextureWrap wrapU = TextureWrap::Repeat, wrapV = TextureWrap::Repeat;
};

struct SceneMaterial {
    std::string name;
    Vec3f baseColor{1.0f};    // linear RGB, multiplies the texture
    int baseColorTexture = -1;  // index into Scene::textures, -1 none
    Vec3f emissive{0.0f};     // linear RGB radiance, multiplies the texture
    int emissiveTexture = -1;
};

struct SceneMesh {
    std::string name;
    int material = -1;                    // index into Scene::materials; -1: white, no emission
    std::vector<Vec3f> positions;         // world space
    std::vector<Vec3f> normals;           // world space, unit length, one per position
    std::vector<Vec2f> uvs;               // one per position, or empty; v down (glTF's convention)
    std::vector<std::uint32_t> indices;   // triangles; counter-clockwise is the front face
    std::size_t triangleCount() const { return indices.size() / 3; }
};

enum class LightType : std::uint8_t { Directional, Point };

// Punctual lights in glTF's units (KHR_lights_punctual): `color` is colour x intensity, in
// lux for directional lights and candela for point lights.
struct SceneLight {
    std::string name;
    LightType type = LightType::Directional;
    Vec3f color{1.0f};
    Vec3f direction{0.0f, -1.0f, 0.0f};  // directional: the way the light travels (unit)
    Vec3f position{0.0f};                // point
};

struct SceneNode {
    std::string name;
    Vec3d position{0.0};
};

struct ENVMAP_API Scene {
    std::string path;
    std::vector<SceneMesh> meshes;
    std::vector<SceneMaterial> materials;
    std::vector<SceneTexture> textures;
    std::vector<SceneLight> lights;
    std::vector<SceneNode> nodes;
    std::shared_ptr<const EnvMap> background;  // null: rays that miss see black
    std::string backgroundPath;

    std::size_t triangleCount() const;
    // Axis-aligned bounds of all vertices; min > max when the scene has no triangles.
    Vec3d boundsMin() const;
    Vec3d boundsMax() const;
};

// The largest coordinate (absolute, world units) of a probe, a vertex or a point light that a
// bake accepts. Embree's rays must start within FLT_LARGE = 1.844e18 of the origin (its
// RayK::valid() asserts it and aborts the process); a ray from the probe may start a shadow ray
// at any vertex, so both are bounded, with a margin, by 1e18.
inline constexpr double kMaxSceneCoordinate = 1e18;

// Throws Error(Input) naming `what` (the scene's file) and the first vertex or point light of
// `scene` beyond kMaxSceneCoordinate.
ENVMAP_API void checkSceneExtent(const Scene& scene, const std::string& what);

struct SceneOptions {
    std::string background;         // environment map file; overrides the scene's own
    ReadOptions backgroundRead;     // how to read it (format/layout hints)
    bool textures = true;           // false: factors only, no texture is decoded
    bool sceneBackground = true;    // false: ignore a background named inside the scene
    // The most triangles a scene may hold once glTF nodes have instanced their meshes (each
    // instance is a copy, about 270 bytes a triangle with the ray tracer's structures): a
    // scene beyond it is Error(Input) before the copies are made. 0: no limit.
    std::int64_t maxTriangles = kDefaultMaxTriangles;
    // true: every file the scene names (glTF buffers and images, OBJ material libraries and
    // textures, a background in the scene) must lie inside the scene file's folder once links
    // and ".." are resolved; another is Error(Input), before it is opened. For services that
    // bake uploaded scenes; off by default (a local scene may share files with its neighbours).
    bool confine = false;
    static constexpr std::int64_t kDefaultMaxTriangles = 20'000'000;
};

struct SceneReport {
    std::vector<std::string> warnings;
    std::int64_t trianglesRead = 0;        // before cleaning
    std::int64_t droppedNonFinite = 0;     // triangles with a NaN/Inf vertex
    std::int64_t droppedDegenerate = 0;    // zero-area triangles
    std::int64_t repairedNormals = 0;      // file normals that were zero/non-finite, replaced by the face normal
    std::int64_t computedNormals = 0;      // vertices whose normal was computed (the file had none)
    int texturesDecoded = 0;
    int texturesMissing = 0;               // referenced but unreadable: treated as white
};

// Loads a scene by extension (.gltf, .glb, .obj). Throws Error(Input) for unreadable or
// malformed files (a coordinate beyond kMaxSceneCoordinate included), Error(Usage) for an
// unknown extension.
ENVMAP_API Scene loadScene(const std::string& path, const SceneOptions& options = {}, SceneReport* report = nullptr);

// The position of the named node; Error(Usage) listing the names when there is none.
ENVMAP_API Vec3d findNode(const Scene& scene, const std::string& name);

}  // namespace envmap
