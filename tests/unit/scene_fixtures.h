// Small scene files written on the fly for the scene and bake tests: OBJ text and glTF with
// an embedded (base64 data URI) buffer.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace envmap::test {

inline std::string tempPath(const std::string& name) {
    const auto dir = std::filesystem::temp_directory_path() / "envmap_scene_tests";
    std::filesystem::create_directories(dir);
    return (dir / name).string();
}

inline std::string writeText(const std::string& name, const std::string& text) {
    const std::string p = tempPath(name);
    std::ofstream(p, std::ios::binary) << text;
    return p;
}

inline std::string base64(const std::vector<unsigned char>& data) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    std::size_t i = 0;
    for (; i + 2 < data.size(); i += 3) {
        const unsigned v = unsigned(data[i]) << 16 | unsigned(data[i + 1]) << 8 | data[i + 2];
        out += t[v >> 18 & 63]; out += t[v >> 12 & 63]; out += t[v >> 6 & 63]; out += t[v & 63];
    }
    if (i + 1 == data.size()) {
        const unsigned v = unsigned(data[i]) << 16;
        out += t[v >> 18 & 63]; out += t[v >> 12 & 63]; out += "==";
    } else if (i + 2 == data.size()) {
        const unsigned v = unsigned(data[i]) << 16 | unsigned(data[i + 1]) << 8;
        out += t[v >> 18 & 63]; out += t[v >> 12 & 63]; out += t[v >> 6 & 63]; out += '=';
    }
    return out;
}

// Builds the binary buffer of a one-primitive glTF: float3 positions, optional float3
// normals, uint32 indices (empty = non-indexed).
struct GltfMesh {
    std::vector<float> positions;  // xyz...
    std::vector<float> normals;    // xyz... or empty
    std::vector<std::uint32_t> indices;
    int mode = 4;

    // `nodes` is the JSON of the nodes array (the mesh is mesh 0), `extra` more top-level
    // members (with a leading comma), `indexCountOverride` >= 0 lies about the index count.
    std::string json(const std::string& nodes, const std::string& sceneNodes, const std::string& extra = "",
                     long indexCountOverride = -1) const {
        std::vector<unsigned char> bin;
        auto put = [&](const void* p, std::size_t n) {
            const auto* c = static_cast<const unsigned char*>(p);
            bin.insert(bin.end(), c, c + n);
        };
        put(positions.data(), positions.size() * 4);
        const std::size_t nOff = bin.size();
        put(normals.data(), normals.size() * 4);
        const std::size_t iOff = bin.size();
        put(indices.data(), indices.size() * 4);
        const std::size_t nv = positions.size() / 3;
        std::string views = "{\"buffer\":0,\"byteOffset\":0,\"byteLength\":" + std::to_string(nv * 12) + "}";
        std::string accessors = "{\"bufferView\":0,\"componentType\":5126,\"count\":" + std::to_string(nv) +
                                ",\"type\":\"VEC3\"}";
        std::string attrs = "\"POSITION\":0";
        int next = 1;
        if (!normals.empty()) {
            views += ",{\"buffer\":0,\"byteOffset\":" + std::to_string(nOff) + ",\"byteLength\":" + std::to_string(nv * 12) + "}";
            accessors += ",{\"bufferView\":" + std::to_string(next) + ",\"componentType\":5126,\"count\":" +
                         std::to_string(nv) + ",\"type\":\"VEC3\"}";
            attrs += ",\"NORMAL\":" + std::to_string(next);
            ++next;
        }
        std::string prim = "{\"attributes\":{" + attrs + "},\"mode\":" + std::to_string(mode);
        if (!indices.empty()) {
            const long count = indexCountOverride >= 0 ? indexCountOverride : long(indices.size());
            views += ",{\"buffer\":0,\"byteOffset\":" + std::to_string(iOff) + ",\"byteLength\":" +
                     std::to_string(indices.size() * 4) + "}";
            accessors += ",{\"bufferView\":" + std::to_string(next) + ",\"componentType\":5125,\"count\":" +
                         std::to_string(count) + ",\"type\":\"SCALAR\"}";
            prim += ",\"indices\":" + std::to_string(next);
        }
        prim += "}";
        return "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":" + sceneNodes + "}],\"nodes\":" +
               nodes + ",\"meshes\":[{\"name\":\"m\",\"primitives\":[" + prim + "]}],\"buffers\":[{\"byteLength\":" +
               std::to_string(bin.size()) + ",\"uri\":\"data:application/octet-stream;base64," + base64(bin) +
               "\"}],\"bufferViews\":[" + views + "],\"accessors\":[" + accessors + "]" + extra + "}";
    }
};

// OBJ text of an axis-aligned box [lo, hi] as six quads, facing inwards or outwards,
// with material `mtl` (needs a `mtllib` line from the caller, or none).
inline std::string objBox(const float lo[3], const float hi[3], bool inward, int firstVertex = 1) {
    std::string s;
    const float x[2] = {lo[0], hi[0]}, y[2] = {lo[1], hi[1]}, z[2] = {lo[2], hi[2]};
    for (int k = 0; k < 8; ++k)
        s += "v " + std::to_string(x[k & 1]) + " " + std::to_string(y[(k >> 1) & 1]) + " " + std::to_string(z[k >> 2]) + "\n";
    // Outward counter-clockwise quads over corner bits (x | y<<1 | z<<2).
    const int q[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    for (const auto& f : q) {
        s += "f";
        for (int c = 0; c < 4; ++c) s += " " + std::to_string(firstVertex + f[inward ? 3 - c : c]);
        s += "\n";
    }
    return s;
}

}  // namespace envmap::test
