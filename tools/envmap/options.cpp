#include "options.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace envmap::cli {

std::vector<OptionSpec> readOptionSpecs() {
    return {
        {"from", true, "input format if it cannot be detected: cube|latlong|sphere|paraboloid|octahedral-equal-area|octahedral", "F"},
        {"in-layout", true, "input layout: auto|single|sidebyside|separate|hcross|vcross|hstrip|vstrip|exr", "L"},
        {"in-grid", true, "input texel grid: cell (GL) | node (OpenEXR envmap)", "G"},
        {"in-colorspace", true, "colour space of an 8/16-bit input (default: from the file, else sRGB)", "CS"},
    };
}

Format parseFormatOrThrow(const std::string& s, const char* option) { return parseModeOrThrow<Format>(s, option); }
Layout parseLayoutOrThrow(const std::string& s, const char* option) { return parseModeOrThrow<Layout>(s, option); }
Grid parseGridOrThrow(const std::string& s, const char* option) { return parseModeOrThrow<Grid>(s, option); }
Filter parseFilterOrThrow(const std::string& s) { return parseModeOrThrow<Filter>(s, "--filter"); }

ReadOptions readOptionsFrom(const Args& a) {
    ReadOptions r;
    if (a.has("from")) r.format = parseFormatOrThrow(a.get("from"), "--from");
    if (a.has("in-layout")) r.layout = parseLayoutOrThrow(a.get("in-layout"), "--in-layout");
    if (a.has("in-grid")) r.grid = parseModeOrThrow<Grid>(a.get("in-grid"), "--in-grid");
    r.colorspace = a.get("in-colorspace");
    r.threads = a.getInt("threads", 0);  // OpenEXR's decoding threads, where the command has --threads
    return r;
}

std::vector<OptionSpec> rotationOptionSpecs() {
    return {
        {"rotate", true, "rotate the environment: yaw,pitch,roll in degrees (about +Y, +X, +Z); "
                         "for a sphere map this sets the viewer", "Y,P,R"},
        {"matrix", true, "rotate by a 3x3 matrix, 9 numbers, row-major", "M"},
    };
}

Mat3d rotationFrom(const Args& a) {
    if (a.has("rotate") && a.has("matrix"))
        throw Error(Error::Kind::Usage, "--rotate and --matrix cannot be combined");
    if (a.has("rotate")) {
        auto v = a.getDoubles("rotate", 3);
        for (double x : v)
            if (!std::isfinite(x)) throw Error(Error::Kind::Usage, "--rotate: angles must be finite");
        return rotationFromYawPitchRoll(v[0], v[1], v[2]);
    }
    if (a.has("matrix")) {
        auto v = a.getDoubles("matrix", 9);
        Mat3d m;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) m[c][r] = v[r * 3 + c];
        // Must be a rotation: orthonormal with determinant +1.
        const Mat3d e = glm::transpose(m) * m - Mat3d(1.0);
        double err = 0;
        for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 3; ++r) err = std::max(err, std::abs(e[c][r]));
        if (!(err < 1e-6) || !(glm::determinant(m) > 0))
            throw Error(Error::Kind::Usage, "--matrix is not a rotation (orthonormal, determinant +1)");
        return m;
    }
    return Mat3d(1.0);
}

std::vector<OptionSpec> outputOptionSpecs() {
    return {
        {"layout", true, "output layout (default: exr for cubes in .exr, hcross otherwise; sidebyside)", "L"},
        {"grid", true, "output texel grid: auto|cell|node (auto: node for OpenEXR envmaps)", "G"},
        {"pixel-type", true, "EXR pixel type: half|float (default: the input's, float without one; half clamps to +-65504 and counts)", "T"},
        {"half", false, "the same as --pixel-type half"},
        {"compression", true, "EXR compression: none|rle|zips|zip (default)|piz|pxr24|b44|b44a|dwaa|dwab, with a level as zip:9 (zlib 0-9, default 4) or dwaa:45", "C[:L]"},
        {"colorspace", true, "colour space to encode 8/16-bit outputs in (default sRGB)", "CS"},
        {"mips", false, "KTX2 and DDS outputs: the full mip chain, each texel the solid-angle-weighted mean of its 2x2 children"},
    };
}

OutputTarget outputTargetFrom(const Args& a, Format to, const std::string& path) {
    OutputTarget t;
    WriteOptions& wo = t.write;
    const bool exr = extensionOf(path) == ".exr", ktx2 = extensionOf(path) == ".ktx2" || extensionOf(path) == ".dds";
    if (a.has("pixel-type") || a.has("half")) {
        const std::string type = a.has("pixel-type") ? a.get("pixel-type") : "half";
        if (a.has("pixel-type") && a.has("half") && type != "half")
            throw Error(Error::Kind::Usage, "--half and --pixel-type " + type + " contradict each other");
        if (type != "half" && type != "float")
            throw Error(Error::Kind::Usage, "--pixel-type must be half or float, not '" + type + "'");
        if (!exr && !ktx2)
            throw Error(Error::Kind::Usage, "--pixel-type and --half apply to OpenEXR, KTX2 and DDS outputs, not " + path);
        wo.half = type == "half";
        t.pixelTypeGiven = true;
    }
    if (a.has("compression")) {
        const std::string c = a.get("compression");
        const std::size_t colon = c.find(':');
        wo.compression = parseModeOrThrow<ExrCompression>(c.substr(0, colon), "--compression");
        if (colon != std::string::npos) {
            const std::string level = c.substr(colon + 1);
            char* end = nullptr;
            wo.compressionLevel = std::strtod(level.c_str(), &end);
            if (level.empty() || *end != '\0' || wo.compressionLevel < 0)
                throw Error(Error::Kind::Usage, "--compression " + c + ": the level must be a number >= 0");
            const std::string problem = exrCompressionLevelProblem(wo.compression, wo.compressionLevel);
            if (!problem.empty()) throw Error(Error::Kind::Usage, "--compression " + c + ": " + problem);
        }
        if (!exr) throw Error(Error::Kind::Usage, "--compression applies to OpenEXR outputs, not " + path);
    }
    if (ktx2) {
        // KTX2 and DDS store half (R16G16B16A16 float) unless --pixel-type float says.
        if (!t.pixelTypeGiven) wo.half = true;
        t.pixelTypeGiven = true;
        if (a.has("layout"))
            throw Error(Error::Kind::Usage, "--layout has no effect on a KTX2 or DDS output (its cube faces are stored as faces)");
    }
    if (a.has("mips")) {
        if (!ktx2)
            throw Error(Error::Kind::Usage, "--mips has no effect on " + path + " (mip chains are written to .ktx2 and .dds outputs)");
        wo.mips = true;
    }
    wo.colorspace = a.get("colorspace");
    wo.threads = a.getInt("threads", 0);  // OpenEXR's encoding threads, where the command has --threads
    const Layout layout = a.has("layout") ? parseLayoutOrThrow(a.get("layout"), "--layout") : Layout::Auto;
    const std::string grid = a.get("grid", "auto");
    std::optional<Grid> g;
    if (grid != "auto") g = parseModeOrThrow<Grid>(grid, "--grid");
    const envmap::OutputTarget r = outputTarget(to, path, layout, g);  // the library decides
    wo.layout = r.layout;
    t.grid = r.grid;
    return t;
}

std::string extensionOf(const std::string& path) {
    auto slash = path.find_last_of('/');
    auto dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string e = path.substr(dot);
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

}  // namespace envmap::cli
