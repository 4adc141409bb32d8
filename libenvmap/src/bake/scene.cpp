// Scene model: loading dispatch, mesh cleaning and normals, textures, named nodes.
#include "bake/scene_build.h"

#include "envmap/error.h"
#include "envmap/io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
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

}  // namespace

void appendMesh(Scene& scene, RawMesh&& raw, SceneReport& report) {
    const std::size_t nv = raw.positions.size();
    const std::size_t nt = raw.indices.size() / 3;
    report.trianglesRead += std::int64_t(nt);
    const bool fileNormals = raw.normals.size() == nv && nv > 0;
    const auto posId = [&](std::uint32_t v) { return raw.positionId.empty() ? v : raw.positionId[v]; };
    const auto group = [&](std::size_t t) { return raw.smoothing.empty() ? 0u : raw.smoothing[t]; };
    const auto normalUsable = [&](std::uint32_t v) {
        if (!fileNormals || (!raw.hasNormal.empty() && !raw.hasNormal[v])) return false;
        const Vec3f& n = raw.normals[v];
        return finite3(n) && glm::dot(n, n) > 0.0f;
    };

    SceneMesh out;
    out.name = raw.name;
    out.material = raw.material;
    const bool uvs = raw.uvs.size() == nv && nv > 0;

    // Output vertices: a file vertex with a usable normal is kept shared; one whose normal is
    // computed is split per smoothing group (group 0: one vertex per triangle corner, flat).
    std::unordered_map<std::uint64_t, std::uint32_t> vertexOf;
    // Accumulated area-weighted face normals per (position, group) for computed normals.
    std::unordered_map<std::uint64_t, Vec3f> accum;
    std::vector<std::uint64_t> accumKey;  // per output vertex; ~0 when the file's normal is used
    std::uint64_t uniqueCounter = 0;
    constexpr std::uint64_t kFileNormal = ~std::uint64_t(0);

    for (std::size_t t = 0; t < nt; ++t) {
        const std::uint32_t* idx = &raw.indices[3 * t];
        const Vec3f &p0 = raw.positions[idx[0]], &p1 = raw.positions[idx[1]], &p2 = raw.positions[idx[2]];
        if (!finite3(p0) || !finite3(p1) || !finite3(p2)) { ++report.droppedNonFinite; continue; }
        const Vec3f face = glm::cross(p1 - p0, p2 - p0);
        const float area2 = glm::length(face);
        if (!(area2 > 0.0f) || !std::isfinite(area2)) { ++report.droppedDegenerate; continue; }
        const std::uint32_t g = group(t);
        for (int c = 0; c < 3; ++c) {
            const std::uint32_t v = idx[c];
            const bool keep = normalUsable(v);
            std::uint64_t vkey, akey;
            if (keep) {
                vkey = v;
                akey = kFileNormal;
            } else if (g == 0) {
                vkey = (std::uint64_t(1) << 63) | uniqueCounter;
                akey = (std::uint64_t(1) << 63) | uniqueCounter;
                ++uniqueCounter;
            } else {
                vkey = (std::uint64_t(g) << 32) | v;
                akey = (std::uint64_t(g) << 32) | posId(v);
            }
            auto [it, inserted] = vertexOf.try_emplace(vkey, std::uint32_t(out.positions.size()));
            if (inserted) {
                out.positions.push_back(raw.positions[v]);
                out.normals.push_back(keep ? glm::normalize(raw.normals[v]) : Vec3f(0.0f));
                if (uvs) {
                    Vec2f uv = raw.uvs[v];
                    if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) uv = Vec2f(0.0f);
                    out.uvs.push_back(uv);
                }
                accumKey.push_back(akey);
                if (!keep) {
                    if (fileNormals && (raw.hasNormal.empty() || raw.hasNormal[v])) ++report.repairedNormals;
                    else ++report.computedNormals;
                }
            }
            if (akey != kFileNormal) accum[akey] += face;  // |face| = 2 x area: area weighting
            out.indices.push_back(it->second);
        }
    }
    for (std::size_t i = 0; i < out.positions.size(); ++i) {
        if (accumKey[i] == kFileNormal) continue;
        const Vec3f n = accum[accumKey[i]];
        const float l = glm::length(n);
        out.normals[i] = l > 0.0f && std::isfinite(l) ? n / l : Vec3f(0.0f);
    }
    // Opposite faces in one smoothing group can cancel: such vertices take their first face's normal.
    for (std::size_t t = 0; t < out.indices.size() / 3; ++t) {
        const std::uint32_t* idx = &out.indices[3 * t];
        for (int c = 0; c < 3; ++c) {
            Vec3f& n = out.normals[idx[c]];
            if (glm::dot(n, n) > 0.0f) continue;
            n = glm::normalize(glm::cross(out.positions[idx[1]] - out.positions[idx[0]],
                                          out.positions[idx[2]] - out.positions[idx[0]]));
        }
    }
    if (!out.indices.empty()) scene.meshes.push_back(std::move(out));
}

}  // namespace baking

namespace {

std::string lowerExtension(const std::string& path) {
    std::string e = std::filesystem::path(path).extension().string();
    for (auto& ch : e) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    return e;
}

}  // namespace

Scene loadScene(const std::string& path, const SceneOptions& options, SceneReport* reportOut) {
    SceneReport local;
    SceneReport& report = reportOut ? *reportOut : local;
    Scene scene;
    scene.path = path;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw Error(Error::Kind::Input, path + ": no such scene file");
    const std::string ext = lowerExtension(path);
    if (ext == ".gltf" || ext == ".glb") baking::loadGltf(scene, path, options, report);
    else if (ext == ".obj") baking::loadObj(scene, path, options, report);
    else
        throw Error(Error::Kind::Usage, path + ": unknown scene type '" + ext + "' (expected .gltf, .glb or .obj)");

    if (!options.sceneBackground) scene.backgroundPath.clear();
    if (!options.background.empty()) scene.backgroundPath = options.background;
    if (!scene.backgroundPath.empty()) {
        // An explicitly requested background must be readable; one named in the scene file
        // falls back to black with a warning.
        try {
            scene.background = std::make_shared<const EnvMap>(readEnvMap(scene.backgroundPath, options.backgroundRead));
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
