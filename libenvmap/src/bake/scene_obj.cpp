// Wavefront OBJ + MTL scenes through tinyobjloader (header-only: this is its one
// implementation TU). Faces are triangulated by tinyobjloader (fans; quads split in two);
// texture coordinates are flipped to glTF's v-down convention; MTL Kd/map_Kd is the base
// colour, Ke/map_Ke the emission. One mesh per (object, material). An OBJ has no lights or
// background of its own: those come from SceneOptions and the caller.
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>

#include "bake/scene_build.h"

#include "envmap/error.h"

#include <filesystem>
#include <map>

namespace envmap::baking {

void loadObj(Scene& scene, const std::string& path, const SceneOptions& options, SceneReport& report) {
    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.triangulation_method = "simple";
    config.vertex_color = false;
    config.mtl_search_path = directoryOf(path);
    if (!config.mtl_search_path.empty()) config.mtl_search_path += "/";
    tinyobj::ObjReader reader;
    if (!reader.ParseFromFile(path, config)) {
        auto ls = messageLines(reader.Error());
        throw Error(Error::Kind::Input, path + ": not a valid OBJ file: " + (ls.empty() ? "unknown error" : ls.front()));
    }
    for (const auto& w : messageLines(reader.Warning())) {
        // Out-of-range indices make tinyobjloader skip faces; the file is broken, not merely odd.
        if (w.find("out of bounds") != std::string::npos)
            throw Error(Error::Kind::Input, path + ": " + w + " (an index refers past the vertices defined)");
        report.warnings.push_back(path + ": " + w);
    }
    for (const auto& e : messageLines(reader.Error())) report.warnings.push_back(path + ": " + e);

    const tinyobj::attrib_t& a = reader.GetAttrib();
    const auto& mats = reader.GetMaterials();
    const std::size_t nv = a.vertices.size() / 3, nn = a.normals.size() / 3, nt = a.texcoords.size() / 2;
    TextureTable textures(scene, report, options.textures);
    std::map<int, int> materialOf;  // OBJ material -> scene material, converted on first use
    const std::string dir = directoryOf(path);

    auto material = [&](int mi) -> int {
        if (mi < 0 || std::size_t(mi) >= mats.size()) return -1;
        if (auto it = materialOf.find(mi); it != materialOf.end()) return it->second;
        const tinyobj::material_t& m = mats[std::size_t(mi)];
        SceneMaterial s;
        s.name = m.name;
        s.baseColor = Vec3f(m.diffuse[0], m.diffuse[1], m.diffuse[2]);
        s.emissive = Vec3f(m.emission[0], m.emission[1], m.emission[2]);
        const std::string context = path + ": material '" + m.name + "'";
        auto tex = [&](const std::string& name, const tinyobj::texture_option_t& opt) {
            if (name.empty()) return -1;
            const TextureWrap w = opt.clamp ? TextureWrap::Clamp : TextureWrap::Repeat;
            const auto p = std::filesystem::path(name);
            return textures.get(p.is_absolute() ? name : (std::filesystem::path(dir) / p).string(), w, w, context);
        };
        s.baseColorTexture = tex(m.diffuse_texname, m.diffuse_texopt);
        s.emissiveTexture = tex(m.emissive_texname, m.emissive_texopt);
        scene.materials.push_back(s);
        return materialOf[mi] = int(scene.materials.size()) - 1;
    };

    for (const auto& shape : reader.GetShapes()) {
        const auto& mesh = shape.mesh;
        const std::size_t faces = mesh.num_face_vertices.size();
        // Split by material, keeping face order.
        std::map<int, std::vector<std::size_t>> byMaterial;
        std::vector<std::size_t> faceStart(faces);
        std::size_t offset = 0;
        for (std::size_t f = 0; f < faces; ++f) {
            faceStart[f] = offset;
            offset += mesh.num_face_vertices[f];
            if (mesh.num_face_vertices[f] != 3) continue;  // triangulated: anything else is a point/line leftover
            byMaterial[f < mesh.material_ids.size() ? mesh.material_ids[f] : -1].push_back(f);
        }
        if (offset > mesh.indices.size())
            throw Error(Error::Kind::Input, path + ": object '" + shape.name + "' has inconsistent face data");
        Vec3d lo(INFINITY), hi(-INFINITY);
        for (auto& [mi, list] : byMaterial) {
            RawMesh raw;
            raw.name = shape.name;
            if (byMaterial.size() > 1 && mi >= 0 && std::size_t(mi) < mats.size()) raw.name += "/" + mats[std::size_t(mi)].name;
            raw.material = material(mi);
            std::map<std::tuple<int, int, int>, std::uint32_t> corner;
            bool anyNormal = false, anyUv = false;
            for (std::size_t f : list) {
                for (int c = 0; c < 3; ++c) {
                    const tinyobj::index_t& ix = mesh.indices[faceStart[f] + std::size_t(c)];
                    if (ix.vertex_index < 0 || std::size_t(ix.vertex_index) >= nv)
                        throw Error(Error::Kind::Input, path + ": object '" + shape.name + "': vertex index " +
                                                            std::to_string(ix.vertex_index + 1) + " is out of range (" +
                                                            std::to_string(nv) + " vertices)");
                    if (ix.normal_index >= 0 && std::size_t(ix.normal_index) >= nn)
                        throw Error(Error::Kind::Input, path + ": object '" + shape.name + "': normal index " +
                                                            std::to_string(ix.normal_index + 1) + " is out of range (" +
                                                            std::to_string(nn) + " normals)");
                    if (ix.texcoord_index >= 0 && std::size_t(ix.texcoord_index) >= nt)
                        throw Error(Error::Kind::Input, path + ": object '" + shape.name + "': texture coordinate index " +
                                                            std::to_string(ix.texcoord_index + 1) + " is out of range (" +
                                                            std::to_string(nt) + " coordinates)");
                    auto [it, inserted] = corner.try_emplace({ix.vertex_index, ix.normal_index, ix.texcoord_index},
                                                             std::uint32_t(raw.positions.size()));
                    if (inserted) {
                        const std::size_t v = std::size_t(ix.vertex_index);
                        raw.positions.emplace_back(a.vertices[3 * v], a.vertices[3 * v + 1], a.vertices[3 * v + 2]);
                        raw.positionId.push_back(std::uint32_t(v));
                        if (ix.normal_index >= 0) {
                            const std::size_t n = std::size_t(ix.normal_index);
                            raw.normals.emplace_back(a.normals[3 * n], a.normals[3 * n + 1], a.normals[3 * n + 2]);
                            raw.hasNormal.push_back(1);
                            anyNormal = true;
                        } else {
                            raw.normals.emplace_back(0.0f);
                            raw.hasNormal.push_back(0);
                        }
                        if (ix.texcoord_index >= 0) {
                            const std::size_t t = std::size_t(ix.texcoord_index);
                            raw.uvs.emplace_back(a.texcoords[2 * t], 1.0f - a.texcoords[2 * t + 1]);  // OBJ v is up
                            anyUv = true;
                        } else {
                            raw.uvs.emplace_back(0.0f);
                        }
                        const Vec3d p(raw.positions.back());
                        if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
                            lo = glm::min(lo, p);
                            hi = glm::max(hi, p);
                        }
                    }
                    raw.indices.push_back(it->second);
                }
                raw.smoothing.push_back(f < mesh.smoothing_group_ids.size() ? mesh.smoothing_group_ids[f] : 0u);
            }
            if (!anyNormal) { raw.normals.clear(); raw.hasNormal.clear(); }
            if (!anyUv) raw.uvs.clear();
            appendMesh(scene, std::move(raw), report);
        }
        if (!shape.name.empty() && lo.x <= hi.x) scene.nodes.push_back({shape.name, 0.5 * (lo + hi)});
    }
}

}  // namespace envmap::baking
