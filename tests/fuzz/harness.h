// Fuzz harnesses: one function per libFuzzer target, shared by the targets (tests/fuzz/fuzz_*.cpp)
// and by tests/unit/test_regress.cpp, which replays the seed corpus and every crash found so
// far (tests/data/regress/) through the same code in the ordinary test binary.
//
// Contract checked: the library either returns a well-formed result or throws envmap::Error.
// Any other exception escapes (libFuzzer reports it as a crash; the unit test fails), and a
// broken invariant calls check(), which aborts with a message. Memory errors are the
// sanitizers' business.
//
//   readEnvMapInput   byte 0 picks the file extension (.exr .hdr .png .tif) and read options,
//                     the rest is the file (KTX2 and DDS files are found by their magic
//                     numbers under any extension). Files whose header asks for more than 4 Mi pixels
//                     are only opened, not decoded (the decoder would allocate first).
//   layoutInput       shapes, format/layout/grid and pixel bits from the bytes: detectLayout on
//                     raw ints, unpack/pack round trip, sampler lookups on raw directions.
//   objInput          the bytes up to "\n#--mtl--\n" are s.obj, the rest m.mtl.
//   gltfInput         a .glb if the bytes start with "glTF", else a .gltf.
#pragma once

#include <envmap/error.h>
#include <envmap/io.h>
#include <envmap/layout.h>
#include <envmap/sampler.h>
#include <envmap/scene.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace envmap::fuzz {

[[noreturn]] inline void fail(const std::string& what) {
    std::fprintf(stderr, "fuzz invariant broken: %s\n", what.c_str());
    std::abort();
}
inline void check(bool ok, const std::string& what) {
    if (!ok) fail(what);
}

// A private folder for this process's input files, removed at exit.
inline const std::string& scratchDir() {
    static const std::string dir = [] {
        std::string t = (std::getenv("TMPDIR") && *std::getenv("TMPDIR")) ? std::getenv("TMPDIR") : "/tmp";
        t += "/envmap-fuzz-XXXXXX";
        std::vector<char> buf(t.begin(), t.end());
        buf.push_back('\0');
        if (!::mkdtemp(buf.data())) fail("cannot make a scratch folder under " + t);
        std::string d(buf.data());
        static struct Cleanup {
            std::string d;
            ~Cleanup() { std::system(("rm -rf '" + d + "'").c_str()); }
        } cleanup{d};
        return d;
    }();
    return dir;
}

inline std::string writeScratch(const std::string& name, const std::uint8_t* data, std::size_t size) {
    const std::string path = scratchDir() + "/" + name;
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    if (!f) fail("cannot write " + path);
    return path;
}

// Reads bytes from the front of the input; zeros once it is exhausted.
class Bytes {
public:
    Bytes(const std::uint8_t* d, std::size_t n) : d_(d), n_(n) {}
    std::uint8_t u8() { return pos_ < n_ ? d_[pos_++] : 0; }
    std::uint16_t u16() { return std::uint16_t(u8() | (u8() << 8)); }
    std::uint32_t u32() { return std::uint32_t(u16()) | (std::uint32_t(u16()) << 16); }
    float f32() {
        const std::uint32_t b = u32();
        float f;
        std::memcpy(&f, &b, 4);
        return f;
    }
    std::size_t left() const { return n_ - pos_; }

private:
    const std::uint8_t* d_;
    std::size_t n_, pos_ = 0;
};

// Shape invariants of any map the library hands out.
inline void checkMap(const EnvMap& m, const std::string& what) {
    check(!m.empty(), what + ": empty map returned");
    check(m.channels() >= 1 && m.channels() <= 4, what + ": channel count");
    check(m.faceWidth() > 0 && m.faceHeight() > 0, what + ": face size");
    check(m.faceCount() == faceCount(m.format()), what + ": face count");
    if (m.format() == Format::LatLong) check(m.faceWidth() == 2 * m.faceHeight(), what + ": lat-long not 2:1");
    else check(m.faceWidth() == m.faceHeight(), what + ": face not square");
    check(m.storage().pixels().size() ==
              std::size_t(m.faceWidth()) * m.faceHeight() * m.faceCount() * std::size_t(m.channels()),
          what + ": storage size");
}

// Point lookups on a map: with every source value finite and below 1e37 in magnitude, every
// point filter returns a convex combination of source texels (NaN repair reads 0), so each
// output lies in [min, max] of the source (0 included when repairing).
inline void checkLookups(const EnvMap& m, Bytes& in, const std::string& what) {
    float lo = INFINITY, hi = -INFINITY;
    bool nonFinite = false, big = false;
    for (float v : m.storage().pixels()) {
        if (!std::isfinite(v)) { nonFinite = true; continue; }
        big |= std::abs(v) > 1e37f;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    std::vector<Vec3d> dirs{{1, 0, 0}, {0, -1, 0}, {0, 0, -1}, {1, 1, 1}, {-1, 1, -1}, {0, 0, 0},
                            {0, 1e-300, -1}, {-0.0, 0.3, -1}, {0.6, 0.8, 0}, {NAN, 0, 1}};
    for (int i = 0; i < 8 && in.left() >= 12; ++i) dirs.push_back(Vec3d(in.f32(), in.f32(), in.f32()));
    float out[4];
    for (Filter f : {Filter::Nearest, Filter::Bilinear, Filter::Bicubic})
        for (bool repair : {false, true}) {
            const EnvSampler s(m, f, repair);
            const bool bounded = !big && (!nonFinite || repair);
            const float l = repair ? std::min(lo, 0.0f) : lo, h = repair ? std::max(hi, 0.0f) : hi;
            const float tol = 1e-5f * std::max(std::abs(l), std::abs(h)) + 1e-30f;
            for (const Vec3d& d : dirs) {
                s.sample(d, out);
                if (!bounded) continue;
                for (int k = 0; k < m.channels(); ++k)
                    check(out[k] >= l - tol && out[k] <= h + tol,
                          what + ": " + std::string(toString(f)) + " lookup " + std::to_string(out[k]) +
                              " outside the source range [" + std::to_string(l) + ", " + std::to_string(h) + "]");
            }
        }
}

inline void readEnvMapInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return;
    static const char* const ext[] = {".exr", ".hdr", ".png", ".tif"};
    const std::uint8_t sel = data[0];
    const std::string path = writeScratch(std::string("in") + ext[sel & 3], data + 1, size - 1);
    ReadOptions ro;
    switch ((sel >> 2) & 7) {
        case 1: ro.format = Format::Cube; break;
        case 2: ro.format = Format::LatLong; break;
        case 3: ro.format = Format::Paraboloid; break;
        case 4: ro.layout = Layout::ExrCube; break;
        case 5: ro.format = Format::Sphere; ro.grid = Grid::Node; break;
        default: break;
    }
    try {
        const FileInfo fi = readFileInfo(path);
        check(fi.width > 0 && fi.height > 0, "readFileInfo returned a non-positive size");
        if (std::int64_t(fi.width) * fi.height > (std::int64_t(1) << 22)) return;
        const EnvMap m = readEnvMap(path, ro);
        checkMap(m, "readEnvMap");
        if (ro.format) check(m.format() == *ro.format || ro.layout != Layout::Auto, "readEnvMap ignored --from");
        if (m.texelCount() <= 65536) {
            Bytes none(nullptr, 0);
            checkLookups(m, none, "readEnvMap");
        }
    } catch (const Error&) {
    }
}

inline void layoutInput(const std::uint8_t* data, std::size_t size) {
    Bytes in(data, size);
    const std::uint8_t sel = in.u8();
    static const Layout layouts[] = {Layout::Auto,  Layout::Single, Layout::SideBySide, Layout::Separate,
                                     Layout::HCross, Layout::VCross, Layout::HStrip,     Layout::VStrip,
                                     Layout::ExrCube};
    const Format format = Format(sel & 3);
    const Layout layout = layouts[((sel >> 2) & 15) % 9];
    const Grid grid = (sel & 64) ? Grid::Node : Grid::Cell;
    // detectLayout and the error text take any ints, overflowing products included.
    const auto rw = std::int32_t(in.u32()), rh = std::int32_t(in.u32());
    const auto d = detectLayout(rw, rh, (sel & 128) ? std::optional<Format>(format) : std::nullopt);
    if (d) check(rw > 0 && rh > 0 && layoutValidFor(d->format, d->layout), "detectLayout accepted a bad shape");
    (void)expectedShapes(format);
    const int w = 1 + in.u8() % 48, h = 1 + in.u8() % 48, c = 1 + in.u8() % 4;
    Image img(w, h, c);
    for (float& v : img.pixels()) {
        if (in.left() < 4) break;
        v = in.f32();
    }
    EnvMap m;
    try {
        m = unpackLayout(img.view(), format, layout, grid);
    } catch (const Error& e) {
        check(e.kind() == Error::Kind::Input || e.kind() == Error::Kind::Usage, "unpackLayout: unexpected error kind");
        return;
    }
    checkMap(m, "unpackLayout");
    // Packing the unpacked map in the same layout gives the image back (unused cross cells were
    // not read, so compare through a second unpack).
    const Image packed = packLayout(m, layout);
    const EnvMap again = unpackLayout(packed.view(), format, layout, m.grid());
    check(std::memcmp(again.storage().data(), m.storage().data(), m.storage().pixels().size() * sizeof(float)) == 0,
          "pack/unpack round trip changed texel bits");
    checkLookups(m, in, "unpacked map");
}

// Scene invariants (scene.h): indices in range; normals finite and unit where used; material
// and texture references valid.
inline void checkScene(const Scene& s) {
    for (const SceneMesh& m : s.meshes) {
        check(m.indices.size() % 3 == 0, "index count not a multiple of 3");
        check(m.normals.size() == m.positions.size(), "one normal per position");
        check(m.uvs.empty() || m.uvs.size() == m.positions.size(), "uv count");
        check(m.material >= -1 && m.material < int(s.materials.size()), "material index");
        for (std::uint32_t i : m.indices) {
            check(i < m.positions.size(), "index out of range");
            const Vec3f& p = m.positions[i];
            check(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z), "non-finite vertex kept");
            const Vec3f& n = m.normals[i];
            const float l = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
            check(std::isfinite(l) && std::abs(l - 1.0f) < 1e-3f, "normal not unit: " + std::to_string(l));
        }
    }
    for (const SceneMaterial& mat : s.materials) {
        check(mat.baseColorTexture >= -1 && mat.baseColorTexture < int(s.textures.size()), "texture index");
        check(mat.emissiveTexture >= -1 && mat.emissiveTexture < int(s.textures.size()), "texture index");
    }
    for (const SceneTexture& t : s.textures)
        if (t.image) check(t.image->channels() == 4 && !t.image->empty(), "texture not RGBA");
}

inline void sceneInput(const std::string& path) {
    SceneOptions o;
    o.sceneBackground = false;  // a background is readEnvMap, fuzzed on its own
    try {
        SceneReport r;
        const Scene s = loadScene(path, o, &r);
        checkScene(s);
    } catch (const Error&) {
    }
}

inline void objInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view all(reinterpret_cast<const char*>(data), size);
    const std::string_view sep = "\n#--mtl--\n";
    const std::size_t at = all.find(sep);
    const std::string_view obj = all.substr(0, at), mtl = at == std::string_view::npos ? "" : all.substr(at + sep.size());
    writeScratch("m.mtl", reinterpret_cast<const std::uint8_t*>(mtl.data()), mtl.size());
    sceneInput(writeScratch("s.obj", reinterpret_cast<const std::uint8_t*>(obj.data()), obj.size()));
}

inline void gltfInput(const std::uint8_t* data, std::size_t size) {
    const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    sceneInput(writeScratch(glb ? "s.glb" : "s.gltf", data, size));
}

}  // namespace envmap::fuzz
