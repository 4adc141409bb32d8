// Internal: what the glTF and OBJ readers hand to the common cleaning step (scene.cpp).
#pragma once

#include "envmap/scene.h"

#include <map>
#include <string>
#include <vector>

namespace envmap::baking {

// One mesh as read, already in world space. Vertices are the file's (glTF) or the distinct
// (v, vt, vn) corners (OBJ); positionId says which vertices share a position for smoothing.
struct RawMesh {
    std::string name;
    int material = -1;
    std::vector<Vec3f> positions;
    std::vector<Vec3f> normals;      // per vertex, or empty
    std::vector<char> hasNormal;     // per vertex when `normals` is given (OBJ corners may lack one)
    std::vector<Vec2f> uvs;          // per vertex, or empty
    std::vector<std::uint32_t> positionId;  // per vertex, or empty (= the vertex index)
    std::vector<std::uint32_t> indices;     // triangles, all < positions.size() (checked by the reader)
    std::vector<std::uint32_t> smoothing;   // per triangle: 0 = flat normals when computed; else a group; empty = all 0
};

// Cleans `raw` (drops non-finite and zero-area triangles, computes or repairs normals)
// and appends it to the scene. An empty result is not appended.
void appendMesh(Scene& scene, RawMesh&& raw, SceneReport& report);

// The non-empty lines of a loader's message text (tinygltf and tinyobjloader join their
// warnings and errors with '\n'), for one report entry each.
inline std::vector<std::string> messageLines(const std::string& s) {
    std::vector<std::string> out;
    std::size_t b = 0;
    while (b < s.size()) {
        std::size_t e = s.find('\n', b);
        if (e == std::string::npos) e = s.size();
        if (e > b) out.push_back(s.substr(b, e - b));
        b = e + 1;
    }
    return out;
}

// Texture cache: one SceneTexture per (file, wrap) used; decoded at most once.
class TextureTable {
public:
    // `confinedTo`: the scene file whose folder texture files must lie in ("": anywhere).
    TextureTable(Scene& scene, SceneReport& report, bool decode, std::string confinedTo = "")
        : scene_(scene), report_(report), decode_(decode), confinedTo_(std::move(confinedTo)) {}
    // Index into scene.textures for this file. A file that cannot be read gives a white
    // texture (null image) and a warning naming `context`.
    int get(const std::string& path, TextureWrap u, TextureWrap v, const std::string& context);
    // An already decoded image (embedded glTF images).
    int add(const std::string& source, std::shared_ptr<const Image> image, TextureWrap u, TextureWrap v);

private:
    Scene& scene_;
    SceneReport& report_;
    bool decode_;
    std::string confinedTo_;
    std::map<std::string, std::shared_ptr<const Image>> images_;
    std::map<std::string, int> index_;
};

// Any image as linear RGBA (grey replicated, alpha 1 when absent).
std::shared_ptr<const Image> toRgba(Image&& im);

void loadGltf(Scene& scene, const std::string& path, const SceneOptions& options, SceneReport& report);
void loadObj(Scene& scene, const std::string& path, const SceneOptions& options, SceneReport& report);

std::string directoryOf(const std::string& path);
// Whether `file` lies inside the folder of `scenePath` once links and ".." are resolved.
bool insideSceneFolder(const std::string& scenePath, const std::string& file);
// Error(Input) unless it does: "SCENE: WHAT FILE lies outside the scene's folder ...".
void checkConfined(const std::string& scenePath, const std::string& file, const std::string& what);

}  // namespace envmap::baking
