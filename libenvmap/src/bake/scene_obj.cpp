// Wavefront OBJ + MTL scenes through tinyobjloader (header-only: this is its one
// implementation TU). Faces are triangulated by tinyobjloader (fans; quads split in two);
// texture coordinates are flipped to glTF's v-down convention; MTL Kd/map_Kd is the base
// colour, Ke/map_Ke the emission. One mesh per (object, material). An OBJ has no lights or
// background of its own: those come from SceneOptions and the caller.
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>

#include "bake/scene_build.h"

#include "envmap/error.h"

#include <cerrno>
#include <cfloat>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace envmap::baking {

namespace {

// What tinyobjloader lets through: its number parser reads "nan", "inf" and out-of-range
// values as 0 and wraps indices beyond int, and it skips lines it does not know, so a binary
// or random file reads as an empty scene. Here every number of a v, vn or vt line must be a
// finite float, every index of an f, l or p line an integer within int (Wavefront OBJ,
// Appendix B1: v/vt/vn reals, element indices integers); the file must not be empty nor hold a
// NUL byte, and lines other than comments must include an OBJ statement (a file of comments
// alone is an empty scene).
void checkObjText(const std::string& path, bool confine) {
    static const std::set<std::string> kStatements = {
        "v", "vt", "vn", "vp", "f", "l", "p", "o", "g", "s", "usemtl", "mtllib", "cstype", "deg", "bmat", "step",
        "curv", "curv2", "surf", "parm", "trim", "hole", "scrv", "sp", "end", "con", "mg", "bevel", "c_interp",
        "d_interp", "lod", "maplib", "usemap", "shadow_obj", "trace_obj", "ctech", "stech", "call", "csh"};
    std::ifstream in(path, std::ios::binary);
    std::string line;
    bool statement = false, other = false;
    std::error_code ec;
    if (std::filesystem::file_size(path, ec) == 0 && !ec)
        throw Error(Error::Kind::Input, path + ": the file is empty; not an OBJ file");
    const auto fail = [&](std::size_t n, const std::string& why) {
        throw Error(Error::Kind::Input, path + ": line " + std::to_string(n) + ": " + why);
    };
    for (std::size_t n = 1; std::getline(in, line); ++n) {
        if (line.find('\0') != std::string::npos) fail(n, "binary data (a NUL byte); not an OBJ file");
        std::istringstream words(line);
        std::string key, w;
        if (!(words >> key) || key[0] == '#') continue;
        (kStatements.count(key) > 0 ? statement : other) = true;
        if (confine && key == "mtllib")  // tinyobjloader opens these itself
            for (std::string lib; words >> lib;) {
                const std::filesystem::path p(lib);
                checkConfined(path, p.is_absolute() ? lib : (std::filesystem::path(directoryOf(path)) / p).string(),
                              "line " + std::to_string(n) + ": the material library");
            }
        const bool reals = key == "v" || key == "vn" || key == "vt";
        const bool indices = key == "f" || key == "l" || key == "p";
        while ((reals || indices) && words >> w) {
            if (reals) {
                char* end = nullptr;
                const double x = std::strtod(w.c_str(), &end);
                if (end == w.c_str() || *end != '\0') fail(n, "'" + w + "' is not a number (" + key + " line)");
                if (!std::isfinite(x) || std::abs(x) > double(FLT_MAX))
                    fail(n, "'" + w + "' is not a finite single-precision number (" + key + " line)");
                continue;
            }
            std::istringstream parts(w);
            for (std::string part; std::getline(parts, part, '/');) {
                if (part.empty()) continue;
                char* end = nullptr;
                errno = 0;
                const long long i = std::strtoll(part.c_str(), &end, 10);
                if (end == part.c_str() || *end != '\0') fail(n, "'" + w + "' is not a vertex reference (" + key + " line)");
                if (errno == ERANGE || i > INT_MAX || i < -INT_MAX)
                    fail(n, "index " + part + " is out of range (" + key + " line)");
            }
        }
    }
    if (other && !statement)
        throw Error(Error::Kind::Input, path + ": not an OBJ file (no v, f, o, g or other OBJ statement)");
}

// Parses the file; tinyobjloader's warnings and non-fatal errors go to the report.
void readObj(tinyobj::ObjReader& reader, const std::string& path, SceneReport& report) {
    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.triangulation_method = "simple";
    config.vertex_color = false;
    config.mtl_search_path = directoryOf(path);
    if (!config.mtl_search_path.empty()) config.mtl_search_path += "/";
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
}

// Throws unless `index` (0-based, negative = absent) names one of `count` entries; a
// required index must be present.
void checkIndex(int index, bool required, std::size_t count, const std::string& path, const std::string& object,
                const char* what, const char* entries) {
    if ((required || index >= 0) && (index < 0 || std::size_t(index) >= count))
        throw Error(Error::Kind::Input, path + ": object '" + object + "': " + what + " index " +
                                            std::to_string(index + 1) + " is out of range (" + std::to_string(count) +
                                            " " + entries + ")");
}

// Bounding box of the finite positions of one object's meshes.
struct Bounds {
    Vec3d lo = Vec3d(INFINITY), hi = Vec3d(-INFINITY);
    void add(const Vec3d& p) {
        if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
    }
    bool empty() const { return !(lo.x <= hi.x); }
};

// The triangles of one object grouped by material (face order kept), and where each face's
// corners start in mesh.indices.
struct ObjectFaces {
    std::map<int, std::vector<std::size_t>> byMaterial;
    std::vector<std::size_t> faceStart;
};

ObjectFaces groupFaces(const tinyobj::shape_t& shape, const std::string& path) {
    const auto& mesh = shape.mesh;
    const std::size_t faces = mesh.num_face_vertices.size();
    ObjectFaces out;
    out.faceStart.resize(faces);
    std::size_t offset = 0;
    for (std::size_t f = 0; f < faces; ++f) {
        out.faceStart[f] = offset;
        offset += mesh.num_face_vertices[f];
        if (mesh.num_face_vertices[f] != 3) continue;  // triangulated: anything else is a point/line leftover
        out.byMaterial[f < mesh.material_ids.size() ? mesh.material_ids[f] : -1].push_back(f);
    }
    if (offset > mesh.indices.size())
        throw Error(Error::Kind::Input, path + ": object '" + shape.name + "' has inconsistent face data");
    return out;
}

// One file: OBJ materials converted to scene materials on first use, objects to meshes.
class ObjLoader {
public:
    ObjLoader(Scene& scene, const tinyobj::ObjReader& reader, const std::string& path, const SceneOptions& options,
              SceneReport& report)
        : scene_(scene), report_(report), path_(path), a_(reader.GetAttrib()), mats_(reader.GetMaterials()),
          nv_(a_.vertices.size() / 3), nn_(a_.normals.size() / 3), nt_(a_.texcoords.size() / 2),
          textures_(scene, report, options.textures, options.confine ? path : ""), dir_(directoryOf(path)) {}

    // One mesh per material of the object, and a node at its bounding-box centre.
    void addObject(const tinyobj::shape_t& shape) {
        const ObjectFaces faces = groupFaces(shape, path_);
        Bounds bounds;
        for (auto& [mi, list] : faces.byMaterial) {
            RawMesh raw;
            raw.name = shape.name;
            if (faces.byMaterial.size() > 1 && mi >= 0 && std::size_t(mi) < mats_.size())
                raw.name += "/" + mats_[std::size_t(mi)].name;
            raw.material = material(mi);
            addTriangles(shape, faces, list, raw, bounds);
            appendMesh(scene_, std::move(raw), report_);
        }
        if (!shape.name.empty() && !bounds.empty()) scene_.nodes.push_back({shape.name, 0.5 * (bounds.lo + bounds.hi)});
    }

private:
    int material(int mi) {
        if (mi < 0 || std::size_t(mi) >= mats_.size()) return -1;
        if (auto it = materialOf_.find(mi); it != materialOf_.end()) return it->second;
        const tinyobj::material_t& m = mats_[std::size_t(mi)];
        SceneMaterial s;
        s.name = m.name;
        s.baseColor = Vec3f(m.diffuse[0], m.diffuse[1], m.diffuse[2]);
        s.emissive = Vec3f(m.emission[0], m.emission[1], m.emission[2]);
        const std::string context = path_ + ": material '" + m.name + "'";
        s.baseColorTexture = texture(m.diffuse_texname, m.diffuse_texopt, context);
        s.emissiveTexture = texture(m.emissive_texname, m.emissive_texopt, context);
        scene_.materials.push_back(s);
        return materialOf_[mi] = int(scene_.materials.size()) - 1;
    }

    // A texture named in the MTL file, relative to the OBJ's directory unless absolute.
    int texture(const std::string& name, const tinyobj::texture_option_t& opt, const std::string& context) {
        if (name.empty()) return -1;
        const TextureWrap w = opt.clamp ? TextureWrap::Clamp : TextureWrap::Repeat;
        const auto p = std::filesystem::path(name);
        return textures_.get(p.is_absolute() ? name : (std::filesystem::path(dir_) / p).string(), w, w, context);
    }

    // The faces in `list`: each distinct (vertex, normal, texcoord) corner becomes one vertex.
    void addTriangles(const tinyobj::shape_t& shape, const ObjectFaces& faces, const std::vector<std::size_t>& list,
                      RawMesh& raw, Bounds& bounds) const {
        const auto& mesh = shape.mesh;
        std::map<std::tuple<int, int, int>, std::uint32_t> corner;
        bool anyNormal = false, anyUv = false;
        for (std::size_t f : list) {
            for (int c = 0; c < 3; ++c) {
                const tinyobj::index_t& ix = mesh.indices[faces.faceStart[f] + std::size_t(c)];
                checkIndex(ix.vertex_index, true, nv_, path_, shape.name, "vertex", "vertices");
                checkIndex(ix.normal_index, false, nn_, path_, shape.name, "normal", "normals");
                checkIndex(ix.texcoord_index, false, nt_, path_, shape.name, "texture coordinate", "coordinates");
                auto [it, inserted] = corner.try_emplace({ix.vertex_index, ix.normal_index, ix.texcoord_index},
                                                         std::uint32_t(raw.positions.size()));
                if (inserted) {
                    addVertex(ix, raw, anyNormal, anyUv);
                    bounds.add(Vec3d(raw.positions.back()));
                }
                raw.indices.push_back(it->second);
            }
            raw.smoothing.push_back(f < mesh.smoothing_group_ids.size() ? mesh.smoothing_group_ids[f] : 0u);
        }
        if (!anyNormal) { raw.normals.clear(); raw.hasNormal.clear(); }
        if (!anyUv) raw.uvs.clear();
    }

    void addVertex(const tinyobj::index_t& ix, RawMesh& raw, bool& anyNormal, bool& anyUv) const {
        const std::size_t v = std::size_t(ix.vertex_index);
        raw.positions.emplace_back(a_.vertices[3 * v], a_.vertices[3 * v + 1], a_.vertices[3 * v + 2]);
        raw.positionId.push_back(std::uint32_t(v));
        if (ix.normal_index >= 0) {
            const std::size_t n = std::size_t(ix.normal_index);
            raw.normals.emplace_back(a_.normals[3 * n], a_.normals[3 * n + 1], a_.normals[3 * n + 2]);
            raw.hasNormal.push_back(1);
            anyNormal = true;
        } else {
            raw.normals.emplace_back(0.0f);
            raw.hasNormal.push_back(0);
        }
        if (ix.texcoord_index >= 0) {
            const std::size_t t = std::size_t(ix.texcoord_index);
            raw.uvs.emplace_back(a_.texcoords[2 * t], 1.0f - a_.texcoords[2 * t + 1]);  // OBJ v is up
            anyUv = true;
        } else {
            raw.uvs.emplace_back(0.0f);
        }
    }

    Scene& scene_;
    SceneReport& report_;
    const std::string& path_;
    const tinyobj::attrib_t& a_;
    const std::vector<tinyobj::material_t>& mats_;
    const std::size_t nv_, nn_, nt_;
    TextureTable textures_;
    std::map<int, int> materialOf_;  // OBJ material -> scene material, converted on first use
    const std::string dir_;
};

}  // namespace

void loadObj(Scene& scene, const std::string& path, const SceneOptions& options, SceneReport& report) {
    checkObjText(path, options.confine);
    tinyobj::ObjReader reader;
    readObj(reader, path, report);
    ObjLoader loader(scene, reader, path, options, report);
    for (const auto& shape : reader.GetShapes()) loader.addObject(shape);
}

}  // namespace envmap::baking
