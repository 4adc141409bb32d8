// Scene model: loading dispatch, mesh cleaning and normals, textures, named nodes.
#include "bake/scene_build.h"

#include "envmap/convert.h"
#include "envmap/error.h"
#include "envmap/io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <unordered_map>

namespace envmap {

std::size_t Scene::triangleCount() const {
    std::size_t n = 0;
    for (const auto& m : meshes) n += m.triangleCount();
    return n;
}

Vec3d Scene::boundsMin() const {
    Vec3d lo(std::numeric_limits<double>::infinity());
    for (const auto& m : meshes)
        for (const auto& p : m.positions) lo = glm::min(lo, Vec3d(p));
    return lo;
}

Vec3d Scene::boundsMax() const {
    Vec3d hi(-std::numeric_limits<double>::infinity());
    for (const auto& m : meshes)
        for (const auto& p : m.positions) hi = glm::max(hi, Vec3d(p));
    return hi;
}

Vec3d findNode(const Scene& scene, const std::string& name) {
    for (const auto& n : scene.nodes)
        if (n.name == name) return n.position;
    std::string names;
    for (const auto& n : scene.nodes) {
        if (n.name.empty()) continue;
        if (!names.empty()) names += ", ";
        if (names.size() > 300) { names += "..."; break; }
        names += n.name;
    }
    throw Error(Error::Kind::Usage, "no node named '" + name + "' in " + scene.path +
                                        (names.empty() ? " (it has no named nodes)" : "; named nodes: " + names));
}

namespace baking {

std::string directoryOf(const std::string& path) {
    return std::filesystem::path(path).parent_path().string();
}

bool insideSceneFolder(const std::string& scenePath, const std::string& file) {
    namespace fs = std::filesystem;
    std::error_code e1, e2;
    const fs::path dir = fs::weakly_canonical(fs::absolute(fs::path(scenePath)).parent_path(), e1);
    const fs::path f = fs::weakly_canonical(fs::absolute(file), e2);
    if (e1 || e2) return false;
    const fs::path rel = f.lexically_relative(dir);
    return !rel.empty() && *rel.begin() != ".." && !rel.is_absolute();
}

void checkConfined(const std::string& scenePath, const std::string& file, const std::string& what) {
    if (!insideSceneFolder(scenePath, file))
        throw Error(Error::Kind::Input, scenePath + ": " + what + " " + file +
                                            " lies outside the scene's folder (the scene is confined to it)");
}

std::shared_ptr<const Image> toRgba(Image&& im) {
    if (im.channels() == 4) return std::make_shared<const Image>(std::move(im));
    Image out(im.width(), im.height(), 4, 1.0f);
    const int c = im.channels();
    for (int y = 0; y < im.height(); ++y)
        for (int x = 0; x < im.width(); ++x) {
            const float* s = im.at(x, y);
            float* d = out.at(x, y);
            if (c < 3) {
                d[0] = d[1] = d[2] = s[0];
                if (c == 2) d[3] = s[1];
            } else {
                d[0] = s[0]; d[1] = s[1]; d[2] = s[2];
            }
        }
    return std::make_shared<const Image>(std::move(out));
}

int TextureTable::add(const std::string& source, std::shared_ptr<const Image> image, TextureWrap u, TextureWrap v) {
    SceneTexture t;
    t.source = source;
    t.image = std::move(image);
    t.wrapU = u;
    t.wrapV = v;
    scene_.textures.push_back(std::move(t));
    return int(scene_.textures.size()) - 1;
}

int TextureTable::get(const std::string& path, TextureWrap u, TextureWrap v, const std::string& context) {
    const std::string key = path + "#" + std::to_string(int(u)) + std::to_string(int(v));
    if (auto it = index_.find(key); it != index_.end()) return it->second;
    if (!confinedTo_.empty()) checkConfined(confinedTo_, path, context + ": texture");
    std::shared_ptr<const Image> image;
    if (decode_) {
        if (auto it = images_.find(path); it != images_.end()) {
            image = it->second;
        } else {
            try {
                image = toRgba(readImage(path));
                ++report_.texturesDecoded;
            } catch (const Error& e) {
                ++report_.texturesMissing;
                report_.warnings.push_back(context + ": texture " + path + " cannot be read (" + e.what() +
                                           "); using white (the factor alone)");
            }
            images_[path] = image;
        }
    }
    const int i = add(path, image, u, v);
    index_[key] = i;
    return i;
}

namespace {

bool finite3(const Vec3f& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

constexpr std::uint64_t kFileNormal = ~std::uint64_t(0);  // accumulator key of a vertex keeping the file's normal

// The cleaned SceneMesh of one RawMesh. Output vertices: a file vertex with a usable normal is
// kept shared; one whose normal is computed is split per smoothing group (group 0: one vertex
// per triangle corner, flat), its normal the sum of the area-weighted face normals of its
// (position, group).
class MeshCleaner {
public:
    MeshCleaner(const RawMesh& raw, SceneReport& report)
        : raw_(raw), report_(report), fileNormals_(raw.normals.size() == raw.positions.size() && !raw.positions.empty()),
          uvs_(raw.uvs.size() == raw.positions.size() && !raw.positions.empty()) {
        out_.name = raw.name;
        out_.material = raw.material;
    }

    // Triangle t, unless a vertex is not finite or its area is zero (both counted).
    void addTriangle(std::size_t t) {
        const std::uint32_t* idx = &raw_.indices[3 * t];
        const Vec3f &p0 = raw_.positions[idx[0]], &p1 = raw_.positions[idx[1]], &p2 = raw_.positions[idx[2]];
        if (!finite3(p0) || !finite3(p1) || !finite3(p2)) { ++report_.droppedNonFinite; return; }
        Vec3f face = glm::cross(p1 - p0, p2 - p0);
        const float area2 = glm::length(face);
        if (!std::isfinite(area2)) {
            // The float cross product of edges from about 1e19 up overflows: no reason to call
            // the triangle zero-area (the scene's extent check refuses it). In double, scaled
            // back into float's range for the area-weighted normals.
            const glm::dvec3 d = glm::cross(glm::dvec3(p1) - glm::dvec3(p0), glm::dvec3(p2) - glm::dvec3(p0));
            const double a = glm::length(d);
            if (!(a > 0.0) || !std::isfinite(a)) { ++report_.droppedDegenerate; return; }
            face = Vec3f(d * (1e30 / a));
        } else if (!(area2 > 0.0f)) {
            ++report_.droppedDegenerate;
            return;
        }
        const std::uint32_t g = raw_.smoothing.empty() ? 0u : raw_.smoothing[t];
        for (int c = 0; c < 3; ++c) addCorner(idx[c], g, face);
    }

    // The computed normals: each vertex's accumulated face normals, normalised.
    void normaliseComputedNormals() {
        for (std::size_t i = 0; i < out_.positions.size(); ++i) {
            if (accumKey_[i] == kFileNormal) continue;
            const Vec3f n = accum_[accumKey_[i]];
            const float l = glm::length(n);
            out_.normals[i] = l > 0.0f && std::isfinite(l) ? n / l : Vec3f(0.0f);
        }
    }

    // Opposite faces in one smoothing group can cancel: such vertices take their first face's normal.
    void replaceCancelledNormals() {
        for (std::size_t t = 0; t < out_.indices.size() / 3; ++t) {
            const std::uint32_t* idx = &out_.indices[3 * t];
            for (int c = 0; c < 3; ++c) {
                Vec3f& n = out_.normals[idx[c]];
                if (glm::dot(n, n) > 0.0f) continue;
                n = glm::normalize(glm::cross(out_.positions[idx[1]] - out_.positions[idx[0]],
                                              out_.positions[idx[2]] - out_.positions[idx[0]]));
            }
        }
    }

    SceneMesh& mesh() { return out_; }

private:
    bool normalUsable(std::uint32_t v) const {
        if (!fileNormals_ || (!raw_.hasNormal.empty() && !raw_.hasNormal[v])) return false;
        const Vec3f& n = raw_.normals[v];
        return finite3(n) && glm::dot(n, n) > 0.0f;
    }

    // Corner v of a triangle of smoothing group g with face normal `face` (|face| = 2 x area).
    void addCorner(std::uint32_t v, std::uint32_t g, const Vec3f& face) {
        const bool keep = normalUsable(v);
        std::uint64_t vkey, akey;
        if (keep) {
            vkey = v;
            akey = kFileNormal;
        } else if (g == 0) {
            vkey = (std::uint64_t(1) << 63) | uniqueCounter_;
            akey = (std::uint64_t(1) << 63) | uniqueCounter_;
            ++uniqueCounter_;
        } else {
            vkey = (std::uint64_t(g) << 32) | v;
            akey = (std::uint64_t(g) << 32) | (raw_.positionId.empty() ? v : raw_.positionId[v]);
        }
        auto [it, inserted] = vertexOf_.try_emplace(vkey, std::uint32_t(out_.positions.size()));
        if (inserted) addVertex(v, keep, akey);
        if (akey != kFileNormal) accum_[akey] += face;  // area weighting
        out_.indices.push_back(it->second);
    }

    void addVertex(std::uint32_t v, bool keep, std::uint64_t akey) {
        out_.positions.push_back(raw_.positions[v]);
        out_.normals.push_back(keep ? glm::normalize(raw_.normals[v]) : Vec3f(0.0f));
        if (uvs_) {
            Vec2f uv = raw_.uvs[v];
            if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) uv = Vec2f(0.0f);
            out_.uvs.push_back(uv);
        }
        accumKey_.push_back(akey);
        if (!keep) {
            if (fileNormals_ && (raw_.hasNormal.empty() || raw_.hasNormal[v])) ++report_.repairedNormals;
            else ++report_.computedNormals;
        }
    }

    const RawMesh& raw_;
    SceneReport& report_;
    const bool fileNormals_, uvs_;
    SceneMesh out_;
    std::unordered_map<std::uint64_t, std::uint32_t> vertexOf_;
    std::unordered_map<std::uint64_t, Vec3f> accum_;  // per (position, group) of computed normals
    std::vector<std::uint64_t> accumKey_;             // per output vertex; kFileNormal when the file's normal is used
    std::uint64_t uniqueCounter_ = 0;
};

}  // namespace

void appendMesh(Scene& scene, RawMesh&& raw, SceneReport& report) {
    const std::size_t nt = raw.indices.size() / 3;
    report.trianglesRead += std::int64_t(nt);
    MeshCleaner cleaner(raw, report);
    for (std::size_t t = 0; t < nt; ++t) cleaner.addTriangle(t);
    cleaner.normaliseComputedNormals();
    cleaner.replaceCancelledNormals();
    if (!cleaner.mesh().indices.empty()) scene.meshes.push_back(std::move(cleaner.mesh()));
}

}  // namespace baking

namespace {

std::string lowerExtension(const std::string& path) {
    std::string e = std::filesystem::path(path).extension().string();
    for (auto& ch : e) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    return e;
}

}  // namespace

void checkSceneExtent(const Scene& scene, const std::string& what) {
    const auto far = [](const Vec3f& p) {
        return !(std::abs(double(p.x)) <= kMaxSceneCoordinate && std::abs(double(p.y)) <= kMaxSceneCoordinate &&
                 std::abs(double(p.z)) <= kMaxSceneCoordinate);
    };
    const auto text = [](const Vec3f& p) {
        std::ostringstream os;
        os << "(" << p.x << ", " << p.y << ", " << p.z << ")";
        return os.str();
    };
    const std::string limit = "; coordinates must lie within +-1e18 (what single-precision rays can start from)";
    for (const SceneMesh& m : scene.meshes)
        for (const Vec3f& p : m.positions)
            if (baking::finite3(p) && far(p))
                throw Error(Error::Kind::Input, what + ": " + (m.name.empty() ? std::string("a mesh") : "mesh '" + m.name + "'") +
                                                    " has a vertex at " + text(p) + limit);
    for (const SceneLight& l : scene.lights)
        if (l.type == LightType::Point && far(l.position))
            throw Error(Error::Kind::Input, what + ": light '" + l.name + "' is at " + text(l.position) + limit);
}

Scene loadScene(const std::string& path, const SceneOptions& options, SceneReport* reportOut) {
    SceneReport local;
    SceneReport& report = reportOut ? *reportOut : local;
    Scene scene;
    scene.path = path;
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(status)) throw Error(Error::Kind::Input, path + ": no such scene file");
    if (!std::filesystem::is_regular_file(status))
        throw Error(Error::Kind::Input, path + ": is not a regular file (a folder, FIFO, device or socket), not a scene file");
    const std::string ext = lowerExtension(path);
    if (ext == ".gltf" || ext == ".glb") baking::loadGltf(scene, path, options, report);
    else if (ext == ".obj") baking::loadObj(scene, path, options, report);
    else
        throw Error(Error::Kind::Usage, path + ": unknown scene type '" + ext + "' (expected .gltf, .glb or .obj)");

    checkSceneExtent(scene, path);
    if (!options.sceneBackground) scene.backgroundPath.clear();
    if (options.confine && !scene.backgroundPath.empty() && options.background.empty())
        baking::checkConfined(path, scene.backgroundPath, "the background");
    if (!options.background.empty()) scene.backgroundPath = options.background;
    if (!scene.backgroundPath.empty()) {
        // An explicitly requested background must be readable; one named in the scene file
        // falls back to black with a warning.
        try {
            FileInfo fi;
            EnvMap bg = readEnvMap(scene.backgroundPath, options.backgroundRead, &fi);
            // Rays look it up in libenvmap's frame.
            if (bg.convention() != Convention::OpenGl) bg = inConvention(bg, Convention::OpenGl);
            scene.background = std::make_shared<const EnvMap>(std::move(bg));
            report.warnings.insert(report.warnings.end(), fi.warnings.begin(), fi.warnings.end());
        } catch (const Error& e) {
            if (!options.background.empty()) throw;
            report.warnings.push_back(path + ": background " + scene.backgroundPath + " cannot be read (" + e.what() +
                                      "); rays that miss see black");
            scene.backgroundPath.clear();
        }
    }
    if (report.droppedNonFinite > 0)
        report.warnings.push_back(path + ": " + std::to_string(report.droppedNonFinite) +
                                  " triangles with NaN/Inf vertices were dropped");
    if (report.droppedDegenerate > 0)
        report.warnings.push_back(path + ": " + std::to_string(report.droppedDegenerate) +
                                  " zero-area triangles were dropped");
    if (report.repairedNormals > 0)
        report.warnings.push_back(path + ": " + std::to_string(report.repairedNormals) +
                                  " zero or non-finite normals were recomputed from the faces");
    if (scene.triangleCount() == 0)
        report.warnings.push_back(path + ": the scene has no triangles; a bake sees only the background");
    return scene;
}

}  // namespace envmap
