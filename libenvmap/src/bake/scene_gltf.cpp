// glTF 2.0 scenes through tinygltf (Khronos glTF 2.0 specification, sections 3.5-3.9).
//
// tinygltf is used header-only: this is its one implementation TU. Its stb_image decoding is
// compiled out (TINYGLTF_NO_STB_IMAGE) and external images are not even read
// (TINYGLTF_NO_EXTERNAL_IMAGE): textures are decoded later through readImage, and only those
// a material in the drawn scene references. Embedded images (data URIs, buffer views) are kept
// as encoded bytes and decoded the same way when referenced.
//
// tiny_gltf.h includes nlohmann/json.hpp under `#pragma GCC visibility push(hidden)`; any
// libc function first declared there (getpid, via json.hpp's system headers) would become a
// hidden undefined symbol and break the link. Including them first keeps default visibility.
#include <nlohmann/json.hpp>
#include <unistd.h>

#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wshadow=local"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#endif
#include <tiny_gltf.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include "bake/scene_build.h"

#include "envmap/error.h"
#include "envmap/io.h"

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/quaternion.hpp>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace envmap::baking {

namespace {

using glm::dmat4;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
    throw Error(Error::Kind::Input, path + ": " + what);
}

// Keeps embedded image bytes undecoded (Image::as_is) for decoding on demand.
bool keepImageBytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                    const unsigned char* bytes, int size, void*) {
    image->image.assign(bytes, bytes + (size > 0 ? size : 0));
    image->as_is = true;
    return true;
}

std::string percentDecode(const std::string& s) {
    std::string r;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
            std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
            r += char(std::stoi(s.substr(i + 1, 2), nullptr, 16));
            i += 2;
        } else {
            r += s[i];
        }
    }
    return r;
}

// A checked view of an accessor's elements.
struct AccessorView {
    const unsigned char* base = nullptr;
    std::size_t stride = 0, count = 0;
    int components = 0, componentType = 0;
    bool normalized = false;

    double component(std::size_t i, int k) const {
        const unsigned char* p = base + i * stride;
        switch (componentType) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p + 4 * k, 4); return f; }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: { double v = p[k]; return normalized ? v / 255.0 : v; }
            case TINYGLTF_COMPONENT_TYPE_BYTE: {
                double v = static_cast<signed char>(p[k]);
                return normalized ? std::max(v / 127.0, -1.0) : v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                std::uint16_t u; std::memcpy(&u, p + 2 * k, 2);
                return normalized ? u / 65535.0 : double(u);
            }
            case TINYGLTF_COMPONENT_TYPE_SHORT: {
                std::int16_t s; std::memcpy(&s, p + 2 * k, 2);
                return normalized ? std::max(s / 32767.0, -1.0) : double(s);
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { std::uint32_t u; std::memcpy(&u, p + 4 * k, 4); return u; }
            default: return 0.0;
        }
    }
    std::uint32_t index(std::size_t i) const {
        const unsigned char* p = base + i * stride;
        switch (componentType) {
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return p[0];
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { std::uint16_t u; std::memcpy(&u, p, 2); return u; }
            default: { std::uint32_t u; std::memcpy(&u, p, 4); return u; }
        }
    }
};

int componentSize(int t) {
    switch (t) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
        default: return 0;
    }
}

int typeComponents(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR: return 1;
        case TINYGLTF_TYPE_VEC2: return 2;
        case TINYGLTF_TYPE_VEC3: return 3;
        case TINYGLTF_TYPE_VEC4: return 4;
        default: return 0;
    }
}

class GltfReader {
public:
    GltfReader(Scene& scene, const std::string& path, const SceneOptions& options, SceneReport& report)
        : scene_(scene), path_(path), options_(options), report_(report), textures_(scene, report, options.textures, options.confine ? path : ""),
          dir_(directoryOf(path)) {}

    void run() {
        load();
        for (const auto& w : messageLines(warn_)) report_.warnings.push_back(path_ + ": " + w);
        for (const auto& ext : model_.extensionsRequired)
            if (ext != "KHR_lights_punctual" && ext != "KHR_materials_emissive_strength")
                report_.warnings.push_back(path_ + ": required extension " + ext + " is not supported; ignored");

        std::vector<int> roots;
        const tinygltf::Value* extras = &model_.asset.extras;
        if (!model_.scenes.empty()) {
            int s = model_.defaultScene >= 0 ? model_.defaultScene : 0;
            if (std::size_t(s) >= model_.scenes.size()) fail(path_, "scene " + std::to_string(s) + " does not exist");
            roots = model_.scenes[std::size_t(s)].nodes;
            if (model_.scenes[std::size_t(s)].extras.Has("background")) extras = &model_.scenes[std::size_t(s)].extras;
        } else {
            // No scene: the nodes that are nobody's child.
            std::vector<char> child(model_.nodes.size(), 0);
            for (const auto& n : model_.nodes)
                for (int c : n.children)
                    if (c >= 0 && std::size_t(c) < child.size()) child[std::size_t(c)] = 1;
            for (std::size_t i = 0; i < model_.nodes.size(); ++i)
                if (!child[i]) roots.push_back(int(i));
        }
        if (extras->Has("background")) {
            const auto& b = extras->Get("background");
            if (b.IsString()) {
                scene_.backgroundPath = (std::filesystem::path(dir_) / percentDecode(b.Get<std::string>())).string();
            } else {
                report_.warnings.push_back(path_ + ": extras.background is not a string; ignored");
            }
        }
        visited_.assign(model_.nodes.size(), 0);
        for (int r : roots) visit(r, dmat4(1.0), 0);
    }

private:
    // tinygltf's own FileExists opens the file, which blocks on a FIFO until a writer comes.
    static bool fileExists(const std::string& path, void*) {
        std::error_code ec;
        return std::filesystem::exists(path, ec);
    }

    static bool readRegularFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
        if (const auto* confinedTo = static_cast<const std::string*>(user); confinedTo && !insideSceneFolder(*confinedTo, path)) {
            if (err) *err += "File " + path + " lies outside the scene's folder (the scene is confined to it)\n";
            return false;
        }
        std::error_code ec;
        const auto status = std::filesystem::status(path, ec);
        if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
            if (err) *err += "File " + path + " is not a regular file (a folder, FIFO, device or socket)\n";
            return false;
        }
        return tinygltf::ReadWholeFile(out, err, path, nullptr);
    }

    void load() {
        tinygltf::TinyGLTF loader;
        loader.SetImageLoader(keepImageBytes, nullptr);
        // Buffers and images named by URI are read only when they are regular files: a FIFO
        // would block the read for ever, a device never end.
        tinygltf::FsCallbacks fs{&fileExists, &tinygltf::ExpandFilePath, &readRegularFile,
                                 &tinygltf::WriteWholeFile, options_.confine ? const_cast<std::string*>(&path_) : nullptr};
        loader.SetFsCallbacks(fs);
        std::string err;
        const bool binary = std::filesystem::path(path_).extension() == ".glb" ||
                            std::filesystem::path(path_).extension() == ".GLB";
        bool ok = false;
        try {
            ok = binary ? loader.LoadBinaryFromFile(&model_, &err, &warn_, path_)
                        : loader.LoadASCIIFromFile(&model_, &err, &warn_, path_);
        } catch (const std::exception& e) {  // nlohmann::json type errors on malformed input
            fail(path_, std::string("malformed glTF: ") + e.what());
        }
        if (!ok) {
            auto lines = messageLines(err);
            std::string msg = lines.empty() ? "unknown error" : lines.front();
            if (lines.size() > 1) msg += " (and " + std::to_string(lines.size() - 1) + " more)";
            fail(path_, "not a valid glTF 2.0 file: " + msg);
        }
        // glTF 2.0, 3.1 (asset.version "<major>.<minor>"): a major version other than 2 is a
        // different format (glTF 1.0's techniques and shaders), not one to read as 2.0.
        const std::string& version = model_.asset.version;
        if (version.rfind("2.", 0) != 0)
            fail(path_, "asset.version is '" + version + "'; only glTF 2.x files are read (a glTF 1.0 file must be "
                        "converted to 2.0 first)");
    }

    AccessorView accessor(int index, const std::string& what, std::initializer_list<int> types,
                          std::initializer_list<int> componentTypes) {
        if (index < 0 || std::size_t(index) >= model_.accessors.size())
            fail(path_, what + ": accessor " + std::to_string(index) + " does not exist");
        const tinygltf::Accessor& a = model_.accessors[std::size_t(index)];
        const std::string name = what + " (accessor " + std::to_string(index) + ")";
        if (a.sparse.isSparse) fail(path_, name + ": sparse accessors are not supported");
        if (std::find(types.begin(), types.end(), a.type) == types.end())
            fail(path_, name + ": unexpected element type " + std::to_string(a.type));
        if (std::find(componentTypes.begin(), componentTypes.end(), a.componentType) == componentTypes.end())
            fail(path_, name + ": unexpected component type " + std::to_string(a.componentType));
        AccessorView v;
        v.count = a.count;
        v.components = typeComponents(a.type);
        v.componentType = a.componentType;
        v.normalized = a.normalized;
        if (a.count == 0) return v;
        if (a.bufferView < 0 || std::size_t(a.bufferView) >= model_.bufferViews.size())
            fail(path_, name + ": buffer view " + std::to_string(a.bufferView) + " does not exist");
        const tinygltf::BufferView& bv = model_.bufferViews[std::size_t(a.bufferView)];
        if (bv.buffer < 0 || std::size_t(bv.buffer) >= model_.buffers.size())
            fail(path_, name + ": buffer " + std::to_string(bv.buffer) + " does not exist");
        const tinygltf::Buffer& buf = model_.buffers[std::size_t(bv.buffer)];
        const std::uint64_t elem = std::uint64_t(componentSize(a.componentType)) * std::uint64_t(v.components);
        const std::uint64_t stride = bv.byteStride ? bv.byteStride : elem;
        if (stride < elem) fail(path_, name + ": byte stride " + std::to_string(stride) + " is smaller than an element");
        if (a.count > (std::uint64_t(1) << 32)) fail(path_, name + ": too many elements");
        const std::uint64_t need = std::uint64_t(a.byteOffset) + stride * (std::uint64_t(a.count) - 1) + elem;
        if (bv.byteLength > buf.data.size() || bv.byteOffset > buf.data.size() - bv.byteLength)
            fail(path_, name + ": buffer view " + std::to_string(a.bufferView) + " lies outside its buffer");
        if (need > bv.byteLength || a.byteOffset > bv.byteLength)
            fail(path_, name + ": " + std::to_string(a.count) + " elements run past the end of buffer view " +
                            std::to_string(a.bufferView));
        v.base = buf.data.data() + bv.byteOffset + a.byteOffset;
        v.stride = stride;
        return v;
    }

    static dmat4 localMatrix(const tinygltf::Node& n) {
        if (n.matrix.size() == 16) {
            dmat4 m;
            for (int c = 0; c < 4; ++c)
                for (int r = 0; r < 4; ++r) m[c][r] = n.matrix[std::size_t(4 * c + r)];  // column-major (3.5.3)
            return m;
        }
        dmat4 t(1.0), r(1.0), s(1.0);
        if (n.translation.size() == 3) t[3] = glm::dvec4(n.translation[0], n.translation[1], n.translation[2], 1.0);
        if (n.rotation.size() == 4) {
            glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);  // glTF stores x, y, z, w
            const double l = glm::length(q);
            if (l > 0.0 && std::isfinite(l)) r = glm::mat4_cast(q / l);
        }
        if (n.scale.size() == 3) {
            s[0][0] = n.scale[0];
            s[1][1] = n.scale[1];
            s[2][2] = n.scale[2];
        }
        return t * r * s;  // T * R * S (3.5.3)
    }

    void visit(int index, const dmat4& parent, int depth) {
        if (index < 0 || std::size_t(index) >= model_.nodes.size())
            fail(path_, "node " + std::to_string(index) + " does not exist");
        if (visited_[std::size_t(index)]) {
            report_.warnings.push_back(path_ + ": node " + std::to_string(index) +
                                       " is reached twice (the node hierarchy must be a forest); drawn once");
            return;
        }
        if (depth > 1000) fail(path_, "node hierarchy deeper than 1000");
        visited_[std::size_t(index)] = 1;
        const tinygltf::Node& n = model_.nodes[std::size_t(index)];
        const dmat4 world = parent * localMatrix(n);
        const Vec3d origin(world[3]);
        if (!n.name.empty()) scene_.nodes.push_back({n.name, origin});
        if (n.mesh >= 0) {
            if (std::size_t(n.mesh) >= model_.meshes.size())
                fail(path_, "node '" + n.name + "' refers to mesh " + std::to_string(n.mesh) + ", which does not exist");
            addMesh(n.mesh, world);
        }
        if (auto it = n.extensions.find("KHR_lights_punctual"); it != n.extensions.end() && it->second.IsObject() &&
                                                                 it->second.Has("light")) {
            const auto& l = it->second.Get("light");
            if (!l.IsNumber()) fail(path_, "node " + std::to_string(index) + ": KHR_lights_punctual.light is not an index");
            addLight(l.GetNumberAsInt(), world);
        }
        for (int c : n.children) visit(c, world, depth + 1);
    }

    void addLight(int li, const dmat4& world) {
        if (li < 0 || std::size_t(li) >= model_.lights.size())
            fail(path_, "light " + std::to_string(li) + " does not exist");
        const tinygltf::Light& l = model_.lights[std::size_t(li)];
        SceneLight s;
        s.name = l.name;
        Vec3d c(1.0);
        if (l.color.size() == 3) c = Vec3d(l.color[0], l.color[1], l.color[2]);
        s.color = Vec3f(c * l.intensity);
        if (!(std::isfinite(s.color.x) && std::isfinite(s.color.y) && std::isfinite(s.color.z))) {
            report_.warnings.push_back(path_ + ": light '" + l.name + "' has a non-finite intensity; skipped");
            return;
        }
        if (l.type == "directional") {
            s.type = LightType::Directional;
            // Directional lights shine along the node's local -Z (KHR_lights_punctual).
            auto d = safeNormalize(Vec3d(glm::dmat3(world) * Vec3d(0, 0, -1)));
            if (!d) {
                report_.warnings.push_back(path_ + ": light '" + l.name + "' has a degenerate direction; skipped");
                return;
            }
            s.direction = Vec3f(*d);
        } else if (l.type == "point") {
            s.type = LightType::Point;
            s.position = Vec3f(Vec3d(world[3]));
            if (l.range > 0.0)
                report_.warnings.push_back(path_ + ": light '" + l.name +
                                           "': range is ignored (pure inverse-square falloff)");
        } else {
            report_.warnings.push_back(path_ + ": light '" + l.name + "' of type '" + l.type +
                                       "' is not supported (directional and point only); skipped");
            return;
        }
        scene_.lights.push_back(s);
    }

    static TextureWrap wrapOf(int w) {
        if (w == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE) return TextureWrap::Clamp;
        if (w == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT) return TextureWrap::Mirror;
        return TextureWrap::Repeat;
    }

    std::string mimeExtension(const std::string& mime) {
        if (mime == "image/png") return ".png";
        if (mime == "image/jpeg") return ".jpg";
        if (mime == "image/ktx2") return ".ktx2";
        if (mime == "image/webp") return ".webp";
        return ".img";
    }

    // Texture index in the scene for glTF texture `ti`, -1 if none.
    int texture(int ti, const std::string& context) {
        if (ti < 0) return -1;
        if (std::size_t(ti) >= model_.textures.size())
            fail(path_, context + ": texture " + std::to_string(ti) + " does not exist");
        const tinygltf::Texture& t = model_.textures[std::size_t(ti)];
        TextureWrap u = TextureWrap::Repeat, v = TextureWrap::Repeat;
        if (t.sampler >= 0) {
            if (std::size_t(t.sampler) >= model_.samplers.size())
                fail(path_, context + ": sampler " + std::to_string(t.sampler) + " does not exist");
            u = wrapOf(model_.samplers[std::size_t(t.sampler)].wrapS);
            v = wrapOf(model_.samplers[std::size_t(t.sampler)].wrapT);
        }
        if (t.source < 0 || std::size_t(t.source) >= model_.images.size())
            fail(path_, context + ": texture " + std::to_string(ti) + " has no image " + std::to_string(t.source));
        const tinygltf::Image& im = model_.images[std::size_t(t.source)];
        if (!im.as_is && !im.uri.empty()) {
            const std::string file = (std::filesystem::path(dir_) / percentDecode(im.uri)).string();
            return textures_.get(file, u, v, context);
        }
        // Embedded: decoded through a temporary file so that the same readImage colour path
        // applies. mkstemps creates it with O_EXCL and mode 0600 under a random name, so a name
        // planted in the shared temporary folder (a link, a FIFO) is never opened.
        const std::string source = path_ + "#image" + std::to_string(t.source);
        auto key = embedded_.find(t.source);
        std::shared_ptr<const Image> image;
        if (key != embedded_.end()) {
            image = key->second;
        } else if (options_.textures) {
            const std::string ext = mimeExtension(im.mimeType);
            std::string name = (std::filesystem::temp_directory_path() / ("envmap-gltf-XXXXXX" + ext)).string();
            std::string tmp;
            try {
                const int fd = ::mkstemps(name.data(), int(ext.size()));
                if (fd < 0)
                    throw Error(Error::Kind::Input, std::string("cannot create a temporary file (") + std::strerror(errno) + ")");
                tmp = name;
                const unsigned char* p = im.image.data();
                std::size_t left = im.image.size();
                int e = 0;
                while (left > 0) {
                    const ssize_t n = ::write(fd, p, left);
                    if (n < 0 && errno == EINTR) continue;
                    if (n <= 0) {
                        e = n < 0 ? errno : ENOSPC;
                        break;
                    }
                    p += n;
                    left -= std::size_t(n);
                }
                if (::close(fd) != 0 && !e) e = errno;
                if (e) throw Error(Error::Kind::Input, std::string("cannot write a temporary file (") + std::strerror(e) + ")");
                image = toRgba(readImage(tmp));
                ++report_.texturesDecoded;
            } catch (const Error& e) {
                ++report_.texturesMissing;
                report_.warnings.push_back(context + ": embedded image " + std::to_string(t.source) +
                                           " cannot be decoded (" + e.what() + "); using white (the factor alone)");
            }
            if (!tmp.empty()) ::unlink(tmp.c_str());
            embedded_[t.source] = image;
        }
        return textures_.add(source, image, u, v);
    }

    // Scene material index for glTF material `mi` (-1: default), converted on first use.
    int material(int mi, int* texCoord) {
        *texCoord = 0;
        if (mi < 0) return -1;
        if (std::size_t(mi) >= model_.materials.size())
            fail(path_, "material " + std::to_string(mi) + " does not exist");
        const tinygltf::Material& m = model_.materials[std::size_t(mi)];
        const auto& pbr = m.pbrMetallicRoughness;
        *texCoord = pbr.baseColorTexture.index >= 0 ? pbr.baseColorTexture.texCoord : m.emissiveTexture.texCoord;
        if (auto it = materials_.find(mi); it != materials_.end()) return it->second;
        const std::string context = path_ + ": material '" + m.name + "'";
        SceneMaterial s;
        s.name = m.name;
        if (pbr.baseColorFactor.size() >= 3)
            s.baseColor = Vec3f(float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]), float(pbr.baseColorFactor[2]));
        if (m.emissiveFactor.size() == 3)
            s.emissive = Vec3f(float(m.emissiveFactor[0]), float(m.emissiveFactor[1]), float(m.emissiveFactor[2]));
        if (auto it = m.extensions.find("KHR_materials_emissive_strength");
            it != m.extensions.end() && it->second.IsObject() && it->second.Has("emissiveStrength") &&
            it->second.Get("emissiveStrength").IsNumber())
            s.emissive *= float(it->second.Get("emissiveStrength").GetNumberAsDouble());
        s.baseColorTexture = texture(pbr.baseColorTexture.index, context);
        s.emissiveTexture = texture(m.emissiveTexture.index, context);
        if (pbr.baseColorTexture.index >= 0 && m.emissiveTexture.index >= 0 &&
            pbr.baseColorTexture.texCoord != m.emissiveTexture.texCoord)
            report_.warnings.push_back(context + ": base colour and emission use different TEXCOORD sets; both read TEXCOORD_" +
                                       std::to_string(*texCoord));
        for (const auto* ti : {&pbr.baseColorTexture, &m.emissiveTexture})
            if (ti->extensions.count("KHR_texture_transform"))
                report_.warnings.push_back(context + ": KHR_texture_transform is not supported; ignored");
        for (const Vec3f& c : {s.baseColor, s.emissive})
            if (!(std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z)))
                fail(path_, "material '" + m.name + "' has a non-finite colour factor");
        scene_.materials.push_back(s);
        materials_[mi] = int(scene_.materials.size()) - 1;
        return materials_[mi];
    }

    void addMesh(int meshIndex, const dmat4& world) {
        const tinygltf::Mesh& mesh = model_.meshes[std::size_t(meshIndex)];
        const glm::dmat3 m3(world);
        const glm::dmat3 nm = glm::inverseTranspose(m3);
        const bool flip = glm::determinant(m3) < 0.0;  // mirrored: swap winding to keep CCW front (3.7.4)
        for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
            const tinygltf::Primitive& p = mesh.primitives[pi];
            const std::string what = "mesh '" + mesh.name + "' (" + std::to_string(meshIndex) + ") primitive " +
                                     std::to_string(pi);
            if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
                p.mode != TINYGLTF_MODE_TRIANGLE_FAN && p.mode != -1) {
                report_.warnings.push_back(path_ + ": " + what + " draws points or lines; skipped");
                continue;
            }
            auto pos = p.attributes.find("POSITION");
            if (pos == p.attributes.end()) {
                report_.warnings.push_back(path_ + ": " + what + " has no POSITION; skipped");
                continue;
            }
            // The triangle budget, before this instance's copy is made.
            {
                const int source = p.indices >= 0 ? p.indices : pos->second;
                const std::int64_t n = source >= 0 && std::size_t(source) < model_.accessors.size()
                                           ? std::int64_t(model_.accessors[std::size_t(source)].count)
                                           : 0;
                instanced_ += p.mode == TINYGLTF_MODE_TRIANGLES || p.mode == -1 ? n / 3 : std::max<std::int64_t>(n - 2, 0);
                if (options_.maxTriangles > 0 && instanced_ > options_.maxTriangles)
                    fail(path_, "the nodes instance more than " + std::to_string(options_.maxTriangles) +
                                    " triangles (the triangle budget; at " + what + " of a node using mesh " +
                                    std::to_string(meshIndex) + "): raise it with --max-triangles, or instance fewer");
            }
            RawMesh raw;
            raw.name = mesh.name.empty() ? "mesh" + std::to_string(meshIndex) : mesh.name;
            if (mesh.primitives.size() > 1) raw.name += "/" + std::to_string(pi);
            int texCoord = 0;
            raw.material = material(p.material, &texCoord);

            const AccessorView P = accessor(pos->second, what + " POSITION", {TINYGLTF_TYPE_VEC3},
                                            {TINYGLTF_COMPONENT_TYPE_FLOAT});
            const std::size_t nv = P.count;
            raw.positions.resize(nv);
            for (std::size_t i = 0; i < nv; ++i)
                raw.positions[i] = Vec3f(world * glm::dvec4(P.component(i, 0), P.component(i, 1), P.component(i, 2), 1.0));
            if (auto it = p.attributes.find("NORMAL"); it != p.attributes.end()) {
                const AccessorView N = accessor(it->second, what + " NORMAL", {TINYGLTF_TYPE_VEC3},
                                                {TINYGLTF_COMPONENT_TYPE_FLOAT});
                if (N.count != nv) fail(path_, what + ": NORMAL count differs from POSITION count");
                raw.normals.resize(nv);
                for (std::size_t i = 0; i < nv; ++i)
                    raw.normals[i] = Vec3f(nm * Vec3d(N.component(i, 0), N.component(i, 1), N.component(i, 2)));
            }
            const bool textured = raw.material >= 0 && (scene_.materials[std::size_t(raw.material)].baseColorTexture >= 0 ||
                                                        scene_.materials[std::size_t(raw.material)].emissiveTexture >= 0);
            if (auto it = p.attributes.find("TEXCOORD_" + std::to_string(texCoord)); textured && it != p.attributes.end()) {
                const AccessorView T = accessor(it->second, what + " TEXCOORD", {TINYGLTF_TYPE_VEC2},
                                                {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                                 TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
                if (T.count != nv) fail(path_, what + ": TEXCOORD count differs from POSITION count");
                raw.uvs.resize(nv);
                for (std::size_t i = 0; i < nv; ++i) raw.uvs[i] = Vec2f(float(T.component(i, 0)), float(T.component(i, 1)));
            } else if (textured) {
                report_.warnings.push_back(path_ + ": " + what + " is textured but has no TEXCOORD_" +
                                           std::to_string(texCoord) + "; the texture is not applied");
            }

            std::vector<std::uint32_t> idx;
            if (p.indices >= 0) {
                const AccessorView I = accessor(p.indices, what + " indices", {TINYGLTF_TYPE_SCALAR},
                                                {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                                 TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT});
                idx.resize(I.count);
                for (std::size_t i = 0; i < I.count; ++i) {
                    idx[i] = I.index(i);
                    if (idx[i] >= nv)
                        fail(path_, what + ": index " + std::to_string(idx[i]) + " at position " + std::to_string(i) +
                                        " is out of range (" + std::to_string(nv) + " vertices)");
                }
            } else {
                idx.resize(nv);
                for (std::size_t i = 0; i < nv; ++i) idx[i] = std::uint32_t(i);
            }
            // Triangle lists from the topology (3.7.2.1).
            auto tri = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
                raw.indices.push_back(a);
                raw.indices.push_back(flip ? c : b);
                raw.indices.push_back(flip ? b : c);
            };
            if (p.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
                for (std::size_t i = 0; i + 2 < idx.size(); ++i)
                    tri(idx[i], idx[i + 1 + i % 2], idx[i + 2 - i % 2]);
            } else if (p.mode == TINYGLTF_MODE_TRIANGLE_FAN) {
                for (std::size_t i = 0; i + 2 < idx.size(); ++i) tri(idx[i + 1], idx[i + 2], idx[0]);
            } else {
                if (idx.size() % 3 != 0)
                    report_.warnings.push_back(path_ + ": " + what + ": index count is not a multiple of 3; the rest is ignored");
                for (std::size_t i = 0; i + 2 < idx.size(); i += 3) tri(idx[i], idx[i + 1], idx[i + 2]);
            }
            appendMesh(scene_, std::move(raw), report_);
        }
    }

    Scene& scene_;
    const std::string& path_;
    const SceneOptions& options_;
    std::int64_t instanced_ = 0;  // triangles of the meshes instanced so far
    SceneReport& report_;
    TextureTable textures_;
    std::string dir_;
    tinygltf::Model model_;
    std::string warn_;
    std::vector<char> visited_;
    std::map<int, int> materials_;
    std::map<int, std::shared_ptr<const Image>> embedded_;
};

}  // namespace

void loadGltf(Scene& scene, const std::string& path, const SceneOptions& options, SceneReport& report) {
    GltfReader(scene, path, options, report).run();
}

}  // namespace envmap::baking
